// The neutral scene every loader fills and everything downstream reads.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "datapath/aabb.h"
#include "datapath/affine_transform.h"
#include "datapath/camera.h"

namespace rtsim {

/// A loader or scene error. The message names the file and line (or JSON path) and what was
/// expected, e.g. "scene.obj:12: face index 9 out of range (8 vertices)".
class SceneError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A texture: RGBA8 texels (colour sRGB-encoded, as in glTF / PNG), row-major, top row first.
struct Texture {
    std::string name;
    int width = 0;
    int height = 0;
    std::vector<uint8_t> rgba8;
};

/// A Whitted-style material. glTF pbrMetallicRoughness and OBJ/MTL and NFF map onto it (see
/// the loaders for the mapping).
struct Material {
    std::string name;
    glm::vec3 diffuse{0.8f};        ///< Lambert albedo (linear RGB); glTF baseColorFactor, OBJ Kd
    glm::vec3 specular{0.0f};       ///< Blinn-Phong specular colour; OBJ Ks, NFF Ks
    float shininess = 0.0f;         ///< Blinn-Phong exponent; OBJ Ns, NFF shine
    glm::vec3 emission{0.0f};       ///< emitted radiance; OBJ Ke (or Ka > 1), glTF emissive
    float reflectivity = 0.0f;      ///< mirror reflection weight [0, 1]
    float transmission = 0.0f;      ///< refraction weight [0, 1]; OBJ 1 - d, NFF T
    float ior = 1.5f;               ///< index of refraction; OBJ Ni, NFF ior
    float metallic = 0.0f;          ///< glTF metallic factor (kept for reports)
    float roughness = 1.0f;         ///< glTF roughness factor (kept for reports)
    int32_t diffuse_texture = -1;   ///< index into Scene::textures, -1 for none
};

enum class LightType : uint32_t { Point = 0, Spot = 1, Directional = 2 };

/// A punctual light. Irradiance at distance d from a point/spot light is intensity / d^2;
/// a directional light delivers `intensity` irradiance.
struct Light {
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  ///< direction the light travels (spot, directional)
    glm::vec3 intensity{1.0f};               ///< colour times intensity (linear RGB)
    float inner_cone_cos = 1.0f;             ///< spot: full intensity inside this cone
    float outer_cone_cos = 0.0f;             ///< spot: zero intensity outside this cone
    /// true: irradiance = intensity / d^2 (glTF, built-ins); false: no distance falloff
    /// (NFF, whose lights the SPD renderers never attenuate).
    bool inverse_square = true;
};

/// A triangle with its own vertices, per-vertex normals and UVs and a material index.
struct Triangle {
    glm::vec3 p[3];
    glm::vec3 n[3];
    glm::vec2 uv[3];
    uint32_t material = 0;
};

/// An object of a two-level scene: a mesh in its own coordinate frame, stored once however
/// many instances place it (glTF: one object per mesh).
struct SceneObject {
    std::string name;
    std::vector<Triangle> triangles;  ///< object space, as the file gives them (winding unflipped)
};

/// An instance: an object placed in the world by an affine transform (glTF: one per node that
/// references a mesh, in the scene's depth-first node order).
struct SceneInstance {
    std::string name;               ///< where it comes from, e.g. "nodes[3] 'wheel'"
    uint32_t object = 0;            ///< index into Scene::objects
    AffineTransform to_world;       ///< object -> world (the node's world matrix, rounded to float)
    AffineTransform to_object;      ///< world -> object: the inverse, computed in double
    bool identity = false;          ///< both transforms exactly the identity
    bool mirrored = false;          ///< negative determinant (the flattened copy flips the winding)
    /// Its copy in the flattened Scene::triangles: triangles [first_triangle, first_triangle +
    /// object's count) are the object's triangles in order, transformed (corners 1 and 2
    /// swapped when mirrored). A triangle's index there is its id in both scene forms.
    uint32_t first_triangle = 0;
};

/// A node of the scene's hierarchy (glTF: each node of the scene, in depth-first order, so a
/// parent comes before its children): its local transform and the object it places. Kept so
/// that an animation can move nodes and the instances below them be placed again.
struct SceneNode {
    std::string name;          ///< e.g. "nodes[3]"
    int32_t parent = -1;       ///< index into Scene::nodes, -1 for a root
    /// Local transform: `matrix` if has_matrix, else T · R · S of the parts present (absent
    /// parts are left out of the product, not multiplied in as identities).
    bool has_matrix = false;
    glm::dmat4 matrix{1.0};
    bool has_translation = false, has_rotation = false, has_scale = false;
    glm::dvec3 translation{0.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  ///< w, x, y, z; normalised where used
    glm::dvec3 scale{1.0};
    int32_t object = -1;       ///< the Scene::objects entry its mesh is, -1 for none
};

/// What an animation channel moves.
enum class AnimationPath : uint8_t { Translation, Rotation, Scale };
/// How a channel's value runs between keys (glTF LINEAR: lerp, slerp for rotations; STEP).
enum class Interpolation : uint8_t { Linear, Step };

/// One animated property of one node: keys (times in seconds, non-decreasing) and values
/// (x, y, z for translation and scale; the quaternion x, y, z, w for rotation). Before the
/// first key the first value holds, after the last the last.
struct AnimationChannel {
    std::string name;            ///< e.g. "animations[0].channels[1]"
    uint32_t node = 0;           ///< index into Scene::nodes
    AnimationPath path = AnimationPath::Translation;
    Interpolation interpolation = Interpolation::Linear;
    std::vector<double> times;
    std::vector<glm::dvec4> values;
};

/// What a loader saw and did (printed by `rtsim scene-info`).
struct LoadStats {
    uint64_t degenerate_dropped = 0;  ///< triangles with zero area, dropped
    uint64_t primitives_skipped = 0;  ///< non-triangle primitives skipped (with a warning)
    uint64_t spheres = 0;             ///< NFF spheres tessellated
    uint64_t cones = 0;               ///< NFF cones / cylinders tessellated
    uint64_t polygons = 0;            ///< polygons triangulated
    uint64_t singular_instances = 0;  ///< glTF nodes whose transform is singular, mesh skipped
};

struct Scene {
    std::string name;     ///< scene name (file stem or built-in name)
    std::string source;   ///< file path or "builtin:NAME"
    /// Every triangle in world space: the flattened scene, which the single-level kd-tree,
    /// the memory image and the chip use. In a scene with instances it is their copies, in
    /// instance order (SceneInstance::first_triangle).
    std::vector<Triangle> triangles;
    /// The two-level form (glTF): objects and their instances. Empty for the single-object
    /// formats (OBJ, NFF, built-ins), whose one object is `triangles` itself.
    std::vector<SceneObject> objects;
    std::vector<SceneInstance> instances;
    /// The hierarchy that placed the instances, and the animation channels that move it (see
    /// scene/animation.h); empty for the single-object formats.
    std::vector<SceneNode> nodes;
    std::vector<AnimationChannel> animations;
    std::vector<Material> materials;  ///< never empty once loaded (a default is added)
    std::vector<Texture> textures;
    std::vector<Light> lights;
    std::optional<Camera> camera;     ///< the scene's own camera, if it has one
    glm::vec3 background{0.0f};       ///< radiance of rays that leave the scene
    std::vector<std::string> warnings;
    LoadStats stats;

    Aabb bounds() const {
        Aabb b;
        for (const Triangle& t : triangles)
            for (const glm::vec3& p : t.p) b.extend(p);
        return b;
    }
};

/// A camera framing the bounding box (used when the scene has none): looking down -Z from in
/// front of the box, 45 degrees vertical field of view.
Camera frameBounds(const Aabb& bounds, int width, int height);

}  // namespace rtsim
