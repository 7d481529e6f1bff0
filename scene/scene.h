// The neutral scene every loader fills and everything downstream reads.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "datapath/aabb.h"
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

/// What a loader saw and did (printed by `rtsim scene-info`).
struct LoadStats {
    uint64_t degenerate_dropped = 0;  ///< triangles with zero area, dropped
    uint64_t primitives_skipped = 0;  ///< non-triangle primitives skipped (with a warning)
    uint64_t spheres = 0;             ///< NFF spheres tessellated
    uint64_t cones = 0;               ///< NFF cones / cylinders tessellated
    uint64_t polygons = 0;            ///< polygons triangulated
};

struct Scene {
    std::string name;     ///< scene name (file stem or built-in name)
    std::string source;   ///< file path or "builtin:NAME"
    std::vector<Triangle> triangles;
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
