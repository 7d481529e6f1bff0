#include "scene/triangulate.h"

#include <cmath>

namespace rtsim {

glm::dvec3 newellNormal(const std::vector<glm::vec3>& poly) {
    glm::dvec3 n(0.0);
    const size_t count = poly.size();
    for (size_t i = 0; i < count; ++i) {
        glm::dvec3 a(poly[i]), b(poly[(i + 1) % count]);
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

namespace {

/// Twice the signed area of the 2D triangle (a, b, c); positive when counter-clockwise.
double cross2(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/// p inside or on the boundary of the counter-clockwise triangle (a, b, c).
bool inTriangle(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c,
                double eps) {
    return cross2(a, b, p) >= -eps && cross2(b, c, p) >= -eps && cross2(c, a, p) >= -eps;
}

}  // namespace

std::vector<std::array<uint32_t, 3>> triangulatePolygon(const std::vector<glm::vec3>& poly) {
    std::vector<std::array<uint32_t, 3>> out;
    const size_t n = poly.size();
    if (n < 3) return out;
    if (n == 3) {
        out.push_back({0, 1, 2});
        return out;
    }
    // Project onto the coordinate plane most perpendicular to the normal, keeping the
    // polygon counter-clockwise in 2D (mirror the projection when the normal points down
    // the dropped axis).
    glm::dvec3 normal = newellNormal(poly);
    glm::dvec3 an = glm::abs(normal);
    int drop = (an.x >= an.y && an.x >= an.z) ? 0 : (an.y >= an.z ? 1 : 2);
    int ax = (drop + 1) % 3, ay = (drop + 2) % 3;
    bool flip = normal[drop] < 0.0;
    std::vector<glm::dvec2> pts(n);
    double extent = 0.0;
    for (size_t i = 0; i < n; ++i) {
        pts[i] = glm::dvec2(poly[i][ax], flip ? -double(poly[i][ay]) : double(poly[i][ay]));
        extent = std::fmax(extent, std::fmax(std::fabs(pts[i].x), std::fabs(pts[i].y)));
    }
    if (!(an[drop] > 0.0) || !std::isfinite(an[drop])) {
        // No area (all points collinear or coincident) or non-finite: a fan; the
        // validation pass drops what is degenerate or rejects what is non-finite.
        for (uint32_t i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
        return out;
    }
    // Tolerance for "on the boundary" and "collinear", relative to the coordinates' size.
    const double eps = 1e-12 * extent * extent;

    // Doubly linked ring of remaining vertices.
    std::vector<uint32_t> prev(n), next(n);
    for (size_t i = 0; i < n; ++i) {
        prev[i] = uint32_t((i + n - 1) % n);
        next[i] = uint32_t((i + 1) % n);
    }
    auto isEar = [&](uint32_t i) {
        uint32_t a = prev[i], c = next[i];
        if (cross2(pts[a], pts[i], pts[c]) <= eps) return false;  // reflex or flat
        for (uint32_t j = next[c]; j != a; j = next[j]) {
            // Vertices coincident with a corner (touching polygons, bridges) do not block.
            if (pts[j] == pts[a] || pts[j] == pts[i] || pts[j] == pts[c]) continue;
            if (inTriangle(pts[j], pts[a], pts[i], pts[c], eps)) return false;
        }
        return true;
    };

    size_t remaining = n;
    uint32_t cur = 0;
    size_t since_clip = 0;  // vertices visited without finding an ear
    while (remaining > 3) {
        uint32_t a = prev[cur], c = next[cur];
        bool flat = std::fabs(cross2(pts[a], pts[cur], pts[c])) <= eps &&
                    glm::dot(pts[cur] - pts[a], pts[c] - pts[cur]) >= 0.0;
        if (flat || pts[cur] == pts[a]) {
            // A straight-through or repeated vertex adds no area: remove it, no triangle.
        } else if (isEar(cur)) {
            out.push_back({a, cur, c});
        } else if (since_clip < remaining) {
            cur = next[cur];
            ++since_clip;
            continue;
        } else {
            // No ear anywhere (self-intersecting polygon or rounding): clip the most convex
            // vertex anyway so the loop always terminates.
            uint32_t best = cur;
            double best_area = -INFINITY;
            uint32_t j = cur;
            for (size_t k = 0; k < remaining; ++k, j = next[j]) {
                double area = cross2(pts[prev[j]], pts[j], pts[next[j]]);
                if (area > best_area) {
                    best_area = area;
                    best = j;
                }
            }
            cur = best;
            a = prev[cur];
            c = next[cur];
            out.push_back({a, cur, c});
        }
        next[a] = c;
        prev[c] = a;
        --remaining;
        since_clip = 0;
        cur = a;  // the neighbours may have become ears
    }
    uint32_t a = prev[cur], c = next[cur];
    if (std::fabs(cross2(pts[a], pts[cur], pts[c])) > eps) out.push_back({a, cur, c});
    return out;
}

}  // namespace rtsim
