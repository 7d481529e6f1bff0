// The Whitted shading math, shared by the golden model and the chip's shading unit: light
// evaluation (point, spot, directional), Lambert + normalised Blinn-Phong, the head-light of
// scenes without lights, mirror reflection, refraction and the weighting of the ray tree.
//
// Radiometric conventions (documented once, used everywhere):
//  - A light delivers irradiance E (at normal incidence) at the shaded point: intensity / d^2
//    for point and spot lights with inverse_square, intensity otherwise, times the spot's
//    cone falloff.
//  - The local model is the classic Whitted / SPD one (as NFF's Kd, Ks, shine mean it, and as
//    the built-in scenes are calibrated), not an energy-normalised BRDF: per light
//        L = E * (diffuse * cos(theta_i) + specular * max(0, n.h)^shininess),   cos > 0,
//    i.e. Lambert WITHOUT the 1/pi: a white plane lit head-on by E = 1 shows radiance 1.
//  - The head-light (scenes without lights) is a light at the eye shining along each ray
//    with irradiance kHeadLightIrradiance = 1, casting no shadow rays: a surface seen along
//    the ray shows albedo * cos (plus its highlight, h being the normal-incidence direction).
//  - Rays that leave the scene return the scene's background radiance.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

namespace rtsim {

/// Irradiance of the head-light (see the file comment).
inline constexpr float kHeadLightIrradiance = 1.0f;

/// Light kinds, numbered as scene/scene.h's LightType (the datapath does not see scene/).
enum class ShadingLightType : uint32_t { Point = 0, Spot = 1, Directional = 2 };

/// A punctual light as the shading datapath reads it.
struct ShadingLight {
    ShadingLightType type = ShadingLightType::Point;
    glm::vec3 position{0.0f};  ///< point and spot lights
    glm::vec3 direction{0.0f, 0.0f,
                        -1.0f};   ///< unit direction the light travels (spot, directional)
    glm::vec3 intensity{1.0f};    ///< linear RGB
    float inner_cone_cos = 1.0f;  ///< spot: full intensity inside this cone
    float outer_cone_cos = 0.0f;  ///< spot: no light outside this cone
    bool inverse_square = true;   ///< point and spot: irradiance falls off as 1 / d^2
};

/// What one light delivers at a point: the unit direction towards it, the distance to it
/// (+inf for directional lights: the shadow ray's tmax), and the irradiance at normal
/// incidence. `irradiance` is zero outside a spot cone or at the light's own position.
struct LightSample {
    glm::vec3 wi{0.0f};
    float distance = 0.0f;
    glm::vec3 irradiance{0.0f};
};

/// The spot cone's smooth falloff: 1 inside the inner cone, 0 outside the outer cone, a
/// smoothstep of the cosine between. An inner cone not wider than the outer one is a hard edge.
inline float spotFalloff(float cos_angle, float inner_cos, float outer_cos) {
    if (!(inner_cos > outer_cos)) return cos_angle >= outer_cos ? 1.0f : 0.0f;
    float x = std::clamp((cos_angle - outer_cos) / (inner_cos - outer_cos), 0.0f, 1.0f);
    return x * x * (3.0f - 2.0f * x);
}

/// Evaluate a light at point p.
inline LightSample illuminate(const ShadingLight& light, const glm::vec3& p) {
    LightSample s;
    if (light.type == ShadingLightType::Directional) {
        s.wi = -light.direction;
        s.distance = std::numeric_limits<float>::infinity();
        s.irradiance = light.intensity;
        return s;
    }
    glm::vec3 to_light = light.position - p;
    float d2 = glm::dot(to_light, to_light);
    if (!(d2 > 0.0f)) return s;
    s.distance = std::sqrt(d2);
    s.wi = to_light / s.distance;
    s.irradiance = light.inverse_square ? light.intensity / d2 : light.intensity;
    if (light.type == ShadingLightType::Spot)
        s.irradiance *= spotFalloff(glm::dot(-s.wi, light.direction), light.inner_cone_cos,
                                    light.outer_cone_cos);
    return s;
}

/// The normal on the side the ray `dir` arrives from (two-sided shading).
inline glm::vec3 faceForward(const glm::vec3& n, const glm::vec3& dir) {
    return glm::dot(n, dir) < 0.0f ? n : -n;
}

/// Interpolated shading normal from per-vertex normals (barycentrics u, v of vertices 1 and
/// 2), turned to the side of `facing_geometric`; falls back to the geometric normal when the
/// vertex normals are absent (zero) or cancel out.
inline glm::vec3 shadingNormal(const glm::vec3& n0, const glm::vec3& n1, const glm::vec3& n2,
                               float u, float v, const glm::vec3& facing_geometric) {
    glm::vec3 n = (1.0f - u - v) * n0 + u * n1 + v * n2;
    float len2 = glm::dot(n, n);
    if (!(len2 > 1e-20f) || !std::isfinite(len2)) return facing_geometric;
    n /= std::sqrt(len2);
    return glm::dot(n, facing_geometric) < 0.0f ? -n : n;
}

/// The local (Whitted) reflection of light arriving from unit direction wi, seen from unit
/// direction wo, with shading normal n facing wo: multiply by the light's irradiance E to get
/// radiance. diffuse * cos(theta_i) + specular * max(0, n.h)^shininess, and 0 when the light
/// is behind the shading normal.
inline glm::vec3 lambertBlinnPhong(const glm::vec3& n, const glm::vec3& wi, const glm::vec3& wo,
                                   const glm::vec3& diffuse, const glm::vec3& specular,
                                   float shininess) {
    float cos_i = glm::dot(n, wi);
    if (!(cos_i > 0.0f)) return glm::vec3(0.0f);
    glm::vec3 f = diffuse * cos_i;
    if (specular.x > 0.0f || specular.y > 0.0f || specular.z > 0.0f) {
        glm::vec3 h = wi + wo;
        float hl2 = glm::dot(h, h);
        if (hl2 > 0.0f) {
            float n_dot_h = std::max(0.0f, glm::dot(n, h) / std::sqrt(hl2));
            f += specular * std::pow(n_dot_h, std::max(0.0f, shininess));
        }
    }
    return f;
}

/// Radiance of the head-light at a surface with facing shading normal n, seen along the
/// unit view direction dir (the light shines along dir from the eye).
inline glm::vec3 headLightRadiance(const glm::vec3& n, const glm::vec3& dir,
                                   const glm::vec3& diffuse, const glm::vec3& specular,
                                   float shininess) {
    return kHeadLightIrradiance * lambertBlinnPhong(n, -dir, -dir, diffuse, specular, shininess);
}

/// Mirror direction of dir about the normal n (either side; n unit).
inline glm::vec3 reflectDirection(const glm::vec3& dir, const glm::vec3& n) {
    return dir - 2.0f * glm::dot(dir, n) * n;
}

/// Snell refraction of the unit direction dir through a surface with unit normal n facing
/// dir's origin side, eta = n_incident / n_transmitted. Returns false on total internal
/// reflection (then the caller reflects instead).
inline bool refractDirection(const glm::vec3& dir, const glm::vec3& n, float eta, glm::vec3& out) {
    float cos_i = -glm::dot(dir, n);
    float sin2_t = eta * eta * std::max(0.0f, 1.0f - cos_i * cos_i);
    if (sin2_t >= 1.0f) return false;
    float cos_t = std::sqrt(1.0f - sin2_t);
    out = glm::normalize(eta * dir + (eta * cos_i - cos_t) * n);
    return true;
}

/// eta for refractDirection: entering the material (the ray meets the side the geometric
/// normal points to, i.e. the outside by the winding convention) goes from 1 to ior.
inline float refractionEta(bool entering, float ior) {
    float i = ior > 0.0f ? ior : 1.0f;
    return entering ? 1.0f / i : i;
}

/// The ray tree's weighting at one hit: emission, plus the local (direct) lighting scaled by
/// what reflection and transmission leave, plus the weighted secondary radiances.
inline glm::vec3 combineRadiance(const glm::vec3& emission, const glm::vec3& direct,
                                 float reflectivity, float transmission, const glm::vec3& reflected,
                                 const glm::vec3& refracted) {
    float local = std::clamp(1.0f - reflectivity - transmission, 0.0f, 1.0f);
    return emission + local * direct + reflectivity * reflected + transmission * refracted;
}

/// Radiance of a ray that leaves the scene: the background, whatever the direction or depth.
inline glm::vec3 missRadiance(const glm::vec3& background) {
    return background;
}

}  // namespace rtsim
