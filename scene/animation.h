// Scenes over time: a node hierarchy (Scene::nodes) moved by animation channels
// (Scene::animations, glTF's translation / rotation / scale channels with linear or step
// interpolation), posed at a frame time. A posed scene has the same objects and new instances
// (and flattened copies); its two-level structure keeps the objects' trees and rebuilds only
// the top level (scene/instanced_tree.h, updateInstances).
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rtsim {

/// The node's local matrix: its matrix, or T · R · S of the parts it has (R from the
/// normalised quaternion), in double.
glm::dmat4 nodeLocalMatrix(const SceneNode& node);

/// True if the scene has animation channels.
inline bool isAnimated(const Scene& scene) { return !scene.animations.empty(); }

/// The time of the last key of any channel (0 without animation), seconds.
double animationEnd(const Scene& scene);

/// The channel's value at `time`: clamped to the first and last keys; between keys linear
/// (spherical for rotations, along the shorter arc) or the earlier key's value (step).
glm::dvec4 sampleChannel(const AnimationChannel& channel, double time);

/// The scene at `time`: every animated node's parts set from its channels, every node's world
/// matrix composed again from the roots, and every object placed again by its node
/// (placeObject: flattened copies and instances, in node order), then validated. Objects,
/// materials, textures, lights and the camera are as loaded (lights and cameras are not moved
/// by animations). Scenes without nodes are returned as they are.
Scene poseScene(const Scene& scene, double time);

}  // namespace rtsim
