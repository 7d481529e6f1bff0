#include "scene/tessellate.h"

#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <utility>

namespace rtsim {

uint64_t icosphereTriangleCount(int level) {
    return 20ull << (2 * level);
}

int coneSegmentCount(int level) {
    return 8 << level;
}

namespace {

/// Unit icosphere at one level as a triangle list of unit vectors (3 per triangle).
std::vector<glm::vec3> buildUnitIcosphere(int level) {
    const float t = (1.0f + std::sqrt(5.0f)) * 0.5f;
    std::vector<glm::vec3> verts = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (glm::vec3& v : verts) v = glm::normalize(v);
    std::vector<std::array<uint32_t, 3>> faces = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int l = 0; l < level; ++l) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
        auto mid = [&](uint32_t a, uint32_t b) {
            auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = midpoints.find(key);
            if (it != midpoints.end()) return it->second;
            verts.push_back(glm::normalize(verts[a] + verts[b]));
            uint32_t id = uint32_t(verts.size() - 1);
            midpoints.emplace(key, id);
            return id;
        };
        std::vector<std::array<uint32_t, 3>> next;
        next.reserve(faces.size() * 4);
        for (const auto& f : faces) {
            uint32_t a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
            next.push_back({f[0], a, c});
            next.push_back({f[1], b, a});
            next.push_back({f[2], c, b});
            next.push_back({a, b, c});
        }
        faces.swap(next);
    }
    std::vector<glm::vec3> out;
    out.reserve(faces.size() * 3);
    for (const auto& f : faces)
        for (uint32_t i : f) out.push_back(verts[i]);
    return out;
}

/// Cached unit icospheres: SPD scenes hold thousands of spheres of one level.
const std::vector<glm::vec3>& unitIcosphere(int level) {
    static std::mutex mutex;
    static std::map<int, std::vector<glm::vec3>> cache;
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(level);
    if (it == cache.end()) it = cache.emplace(level, buildUnitIcosphere(level)).first;
    return it->second;
}

}  // namespace

void appendIcosphere(std::vector<Triangle>& out, const glm::vec3& center, float radius, int level,
                     uint32_t material) {
    const std::vector<glm::vec3>& unit = unitIcosphere(level);
    const bool inside = radius < 0.0f;
    const float r = std::fabs(radius);
    for (size_t i = 0; i < unit.size(); i += 3) {
        Triangle tri;
        for (int k = 0; k < 3; ++k) {
            int src = inside ? (k == 0 ? 0 : 3 - k) : k;  // inside: reverse the winding
            const glm::vec3& d = unit[i + size_t(src)];
            tri.p[k] = center + r * d;
            tri.n[k] = inside ? -d : d;
            // Spherical UVs, for textured procedural spheres.
            tri.uv[k] = glm::vec2(0.5f + std::atan2(d.y, d.x) / (2.0f * float(M_PI)),
                                  std::acos(std::fmax(-1.0f, std::fmin(1.0f, d.z))) / float(M_PI));
        }
        tri.material = material;
        out.push_back(tri);
    }
}

void appendCone(std::vector<Triangle>& out, const glm::vec3& base, float base_radius,
                const glm::vec3& apex, float apex_radius, int level, uint32_t material) {
    const bool inside = base_radius < 0.0f && apex_radius < 0.0f;
    const float rb = std::fabs(base_radius), ra = std::fabs(apex_radius);
    const glm::vec3 axis_vec = apex - base;
    const float height = glm::length(axis_vec);
    const glm::vec3 axis = axis_vec / height;
    // An orthonormal frame (u, v, axis).
    glm::vec3 helper = std::fabs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    glm::vec3 u = glm::normalize(glm::cross(axis, helper));
    glm::vec3 v = glm::cross(axis, u);
    // The side normal leans along the axis by the slope (rb - ra) / height.
    const float slope = (rb - ra) / height;
    const int segments = coneSegmentCount(level);
    auto ring = [&](int i, float r, const glm::vec3& c) {
        float a = 2.0f * float(M_PI) * float(i % segments) / float(segments);
        glm::vec3 radial = std::cos(a) * u + std::sin(a) * v;
        return std::make_pair(c + r * radial, glm::normalize(radial + slope * axis));
    };
    auto emit = [&](std::array<std::pair<glm::vec3, glm::vec3>, 3> v3, std::array<float, 3> su,
                    std::array<float, 3> sv) {
        Triangle t;
        for (int k = 0; k < 3; ++k) {
            int src = inside ? (k == 0 ? 0 : 3 - k) : k;
            t.p[k] = v3[size_t(src)].first;
            t.n[k] = inside ? -v3[size_t(src)].second : v3[size_t(src)].second;
            t.uv[k] = glm::vec2(su[size_t(src)], sv[size_t(src)]);
        }
        t.material = material;
        out.push_back(t);
    };
    for (int i = 0; i < segments; ++i) {
        auto b0 = ring(i, rb, base), b1 = ring(i + 1, rb, base);
        auto a0 = ring(i, ra, apex), a1 = ring(i + 1, ra, apex);
        float s0 = float(i) / float(segments), s1 = float(i + 1) / float(segments);
        // Counter-clockwise seen from outside: base ring then apex ring, around the axis.
        if (rb > 0.0f) emit({b0, b1, a1}, {s0, s1, s1}, {1.0f, 1.0f, 0.0f});
        if (ra > 0.0f) emit({b0, a1, a0}, {s0, s1, s0}, {1.0f, 0.0f, 0.0f});
    }
}

}  // namespace rtsim
