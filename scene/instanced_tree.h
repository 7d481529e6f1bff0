// The two-level acceleration structure of a scene with instances (DESIGN.md "Scenes over
// time"): one SAH kd-tree per object, in the object's own space, and a top-level kd-tree over
// the instances' world bounds whose leaves list instance indices. A ray traced through it
// visits the top-level tree, is taken into an object's space by the instance's inverse
// transform (datapath/affine_transform.h) in each leaf that lists the instance, and walks the
// object's tree there (golden/tracer_instances.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "datapath/aabb.h"
#include "scene/kdtree.h"
#include "scene/scene.h"

namespace rtsim {

struct InstancedTree {
    /// Each object's triangles: Scene::objects[k].triangles, or for a scene without objects
    /// its one object, Scene::triangles (pointers into the scene last built or updated from,
    /// which must outlive the queries).
    std::vector<const std::vector<Triangle>*> object_triangles;
    std::vector<KdTree> objects;          ///< one tree per object, over object_triangles[k]
    /// Scene::instances, or for a scene without objects one identity instance of object 0.
    std::vector<SceneInstance> instances;
    std::vector<Aabb> instance_bounds;    ///< world bounds of each instance's object tree
    KdTree top;                           ///< over instance_bounds; leaves list instances
    double build_seconds = 0.0;           ///< wall time of the whole build
    /// Wall time of the top level alone (instances, bounds, top-level tree): what a new pose
    /// of an animation costs (updateInstances), the objects' trees being kept.
    double top_build_seconds = 0.0;

    /// The instance whose triangles in the flattened scene include triangle `prim` (its
    /// first_triangle is the largest not above it); `prim` must be a valid id.
    uint32_t instanceOf(uint32_t prim) const;
    /// Triangle `prim` of the flattened numbering in world space, as the two-level form has
    /// it: its object's triangle with corners taken to world space by transformPoint and
    /// normals by transformNormal (not renormalised), corners in the object's order.
    Triangle worldTriangle(uint32_t prim) const;
};

/// True when the scene calls for the two-level form: more than one instance, or one whose
/// transform is not the identity (a scene without objects never does).
bool wantsTwoLevel(const Scene& scene);

/// Build the objects' trees (with `params`) and the top-level tree (the same cost model,
/// without perfect splits). Instance bounds are each object tree's box taken through the
/// instance's transform corner by corner in double and rounded outward to float, so they
/// contain the object's transformed triangles.
InstancedTree buildInstancedTree(const Scene& scene, const KdBuildParams& params = {});

/// The structure of `posed`, a pose of the scene `it` was built for (scene/animation.h,
/// poseScene: the same objects, new instances): the objects' trees are kept and only the
/// instances, their bounds and the top-level tree are made again. Returns the wall time of
/// the update, seconds. Throws std::invalid_argument if the objects differ in number or size.
double updateInstances(InstancedTree& it, const Scene& posed, const KdBuildParams& params = {});

}  // namespace rtsim
