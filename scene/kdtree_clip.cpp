#include "scene/kdtree_clip.h"

#include <algorithm>
#include <cmath>

namespace rtsim {

namespace {

/// A triangle clipped by six planes has at most nine vertices; a clip at most doubles the
/// count even for a numerically non-convex polygon, which the guard below relies on.
constexpr int kMaxClipVertices = 32;

/// Keep the part of polygon `in` with sign * (p[axis] - plane) >= 0. Points created on the
/// plane get the plane coordinate exactly, so the clipped bounds end exactly at the plane.
int clipPolygon(const glm::dvec3* in, int n, int axis, double plane, double sign,
                glm::dvec3* out) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const glm::dvec3& p = in[i];
        const glm::dvec3& q = in[(i + 1) % n];
        double dp = sign * (p[axis] - plane);
        double dq = sign * (q[axis] - plane);
        if (dp >= 0.0) out[m++] = p;
        if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) {
            double t = dp / (dp - dq);
            glm::dvec3 r = p + t * (q - p);
            r[axis] = plane;
            out[m++] = r;
        }
    }
    return m;
}

float roundDown(double d) {
    float f = float(d);
    if (double(f) > d) f = std::nextafter(f, -kInfinity);
    return f;
}

float roundUp(double d) {
    float f = float(d);
    if (double(f) < d) f = std::nextafter(f, kInfinity);
    return f;
}

}  // namespace

Aabb clipTriangleToBox(const glm::vec3& v0, const glm::vec3& v1, const glm::vec3& v2,
                       const Aabb& box) {
    Aabb result;
    if (box.empty()) return result;
    glm::dvec3 buf[2][kMaxClipVertices];
    buf[0][0] = glm::dvec3(v0);
    buf[0][1] = glm::dvec3(v1);
    buf[0][2] = glm::dvec3(v2);
    int n = 3;
    int cur = 0;
    for (int axis = 0; axis < 3 && n > 0; ++axis) {
        if (2 * n > kMaxClipVertices) {
            // Cannot happen for a triangle; stay conservative: the bounding box in the box.
            Aabb b;
            b.extend(v0);
            b.extend(v1);
            b.extend(v2);
            for (int a = 0; a < 3; ++a) {
                b.lo[a] = std::max(b.lo[a], box.lo[a]);
                b.hi[a] = std::min(b.hi[a], box.hi[a]);
            }
            return b.empty() ? Aabb{} : b;
        }
        n = clipPolygon(buf[cur], n, axis, double(box.lo[axis]), 1.0, buf[1 - cur]);
        cur = 1 - cur;
        if (n == 0 || 2 * n > kMaxClipVertices) break;
        n = clipPolygon(buf[cur], n, axis, double(box.hi[axis]), -1.0, buf[1 - cur]);
        cur = 1 - cur;
    }
    if (n == 0) return result;
    glm::dvec3 lo = buf[cur][0], hi = buf[cur][0];
    for (int i = 1; i < n; ++i) {
        lo = glm::min(lo, buf[cur][i]);
        hi = glm::max(hi, buf[cur][i]);
    }
    for (int a = 0; a < 3; ++a) {
        result.lo[a] = std::max(roundDown(lo[a]), box.lo[a]);
        result.hi[a] = std::min(roundUp(hi[a]), box.hi[a]);
        if (result.lo[a] > result.hi[a]) return Aabb{};
    }
    return result;
}

}  // namespace rtsim
