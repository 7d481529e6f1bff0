// The three ray/triangle tests in a NumberFormat: every operation's result rounded to the
// format (datapath/format_arith.h), the operations and their order exactly those of the float
// tests (triangle_test_watertight.h, triangle_test_moller.h, triangle_test_unit.h, glm's cross
// and dot), so that fp32 here equals the float tests bit for bit
// (tests/triangle_test_format_test.cpp checks it on random rays).
//
// Watertightness in a format: the watertight test's edge function of an edge depends only on
// the edge's two sheared vertices, each computed from its own coordinates and the ray by the
// same operations; the neighbour across the edge forms the same two products (multiplication
// commutes exactly) and subtracts them the other way round. With any rounding mode the sign
// of a rounded difference is the sign of the exact one, or zero, and zeros are recomputed in
// fp64 (Woop et al.'s fallback), so the two triangles see the edge from opposite sides:
// no holes, in every format, as long as no vertex coordinate relative to the ray origin
// overflows the format (fp16 beyond 65504, fixed:16.16 beyond 32768) — then vertices saturate
// or become inf/NaN and the test rejects. A degenerate triangle in the format (its sheared
// vertices collinear after rounding) is rejected; its neighbours still close the surface
// unless rounding also moves the shared vertex (it cannot: shared vertices are rounded the
// same way). Möller–Trumbore and the unit-triangle test are not watertight in any format
// (not in fp32 either): each triangle computes its own edge tests from its own edge vectors.
// tests/hard_cases_formats_test.cpp measures all of this.
#pragma once

#include <cmath>
#include <utility>

#include <glm/glm.hpp>

#include "datapath/format_arith.h"
#include "datapath/ray.h"
#include "datapath/triangle_test_watertight.h"
#include "datapath/triangle_candidate.h"
#include "datapath/triangle_record.h"

namespace rtsim {

/// A vector of format values.
struct FormatVec3 {
    double x = 0.0, y = 0.0, z = 0.0;
    double operator[](int axis) const { return axis == 0 ? x : axis == 1 ? y : z; }
};

/// `v` converted to the format.
inline FormatVec3 toFormat(const FormatArith& A, const glm::vec3& v) {
    return {A.in(v.x), A.in(v.y), A.in(v.z)};
}
/// a - b, component-wise (glm's operator-).
inline FormatVec3 subIn(const FormatArith& A, const FormatVec3& a, const FormatVec3& b) {
    return {A.sub(a.x, b.x), A.sub(a.y, b.y), A.sub(a.z, b.z)};
}
/// glm::cross in the format.
inline FormatVec3 crossIn(const FormatArith& A, const FormatVec3& x, const FormatVec3& y) {
    return {A.sub(A.mul(x.y, y.z), A.mul(y.y, x.z)), A.sub(A.mul(x.z, y.x), A.mul(y.z, x.x)),
            A.sub(A.mul(x.x, y.y), A.mul(y.x, x.y))};
}
/// glm::dot in the format: (x + y) + z of the products.
inline double dotIn(const FormatArith& A, const FormatVec3& a, const FormatVec3& b) {
    return A.add(A.add(A.mul(a.x, b.x), A.mul(a.y, b.y)), A.mul(a.z, b.z));
}

/// The watertight test's per-ray constants in the format (WatertightRay's).
struct FormatWatertightRay {
    int kx = 0, ky = 1, kz = 2;
    double sx = 0.0, sy = 0.0, sz = 1.0;
    double ox = 0.0, oy = 0.0, oz = 0.0;
};

/// makeWatertightRay in the format (the axes are chosen from the float direction, as there).
inline FormatWatertightRay makeFormatWatertightRay(const FormatArith& A, const Ray& ray) {
    FormatWatertightRay w;
    const glm::vec3 a = glm::abs(ray.dir);
    w.kz = (a.x >= a.y) ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    watertightShearAxes(w.kz, ray.dir[w.kz] < 0.0f, w.kx, w.ky);
    const double dz = A.in(ray.dir[w.kz]);
    w.sx = A.div(A.in(ray.dir[w.kx]), dz);
    w.sy = A.div(A.in(ray.dir[w.ky]), dz);
    w.sz = A.div(1.0, dz);
    w.ox = A.in(ray.org[w.kx]);
    w.oy = A.in(ray.org[w.ky]);
    w.oz = A.in(ray.org[w.kz]);
    return w;
}

/// intersectWatertight in the format.
inline bool intersectWatertightInFormat(const FormatArith& A, const FormatWatertightRay& r,
                                        const TriangleRecord& tri, TriangleCandidate& out) {
    const FormatVec3 v0 = toFormat(A, tri.v0), v1 = toFormat(A, tri.v1), v2 = toFormat(A, tri.v2);
    const double a_kz = A.sub(v0[r.kz], r.oz);
    const double b_kz = A.sub(v1[r.kz], r.oz);
    const double c_kz = A.sub(v2[r.kz], r.oz);
    const double ax = A.sub(A.sub(v0[r.kx], r.ox), A.mul(r.sx, a_kz));
    const double ay = A.sub(A.sub(v0[r.ky], r.oy), A.mul(r.sy, a_kz));
    const double bx = A.sub(A.sub(v1[r.kx], r.ox), A.mul(r.sx, b_kz));
    const double by = A.sub(A.sub(v1[r.ky], r.oy), A.mul(r.sy, b_kz));
    const double cx = A.sub(A.sub(v2[r.kx], r.ox), A.mul(r.sx, c_kz));
    const double cy = A.sub(A.sub(v2[r.ky], r.oy), A.mul(r.sy, c_kz));
    double u = A.sub(A.mul(cx, by), A.mul(cy, bx));
    double v = A.sub(A.mul(ax, cy), A.mul(ay, cx));
    double w = A.sub(A.mul(bx, ay), A.mul(by, ax));
    if (u == 0.0 || v == 0.0 || w == 0.0) {  // the fp64 fallback, rounded to the format
        u = A.in(cx * by - cy * bx);
        v = A.in(ax * cy - ay * cx);
        w = A.in(bx * ay - by * ax);
    }
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return false;
    const double det = A.add(A.add(u, v), w);
    if (!(det != 0.0) || std::isnan(det)) return false;
    const double az = A.mul(r.sz, a_kz);
    const double bz = A.mul(r.sz, b_kz);
    const double cz = A.mul(r.sz, c_kz);
    const double t_scaled = A.add(A.add(A.mul(u, az), A.mul(v, bz)), A.mul(w, cz));
    if ((det > 0.0 && t_scaled < 0.0) || (det < 0.0 && t_scaled > 0.0)) return false;
    const double rcp_det = A.div(1.0, det);
    out.t = float(A.mul(t_scaled, rcp_det));
    out.u = float(A.mul(v, rcp_det));
    out.v = float(A.mul(w, rcp_det));
    // Unlike the float test, a NaN barycentric (0 * inf, when 1 / det overflows a narrow
    // format) rejects too, so that no NaN reaches shading.
    return !std::isnan(out.t) && !std::isnan(out.u) && !std::isnan(out.v);
}

/// intersectMollerTrumbore in the format.
inline bool intersectMollerTrumboreInFormat(const FormatArith& A, const Ray& ray,
                                            const TriangleRecord& tri, TriangleCandidate& out) {
    const FormatVec3 v0 = toFormat(A, tri.v0);
    const FormatVec3 dir = toFormat(A, ray.dir);
    const FormatVec3 e1 = subIn(A, toFormat(A, tri.v1), v0);
    const FormatVec3 e2 = subIn(A, toFormat(A, tri.v2), v0);
    const FormatVec3 p = crossIn(A, dir, e2);
    const double det = dotIn(A, e1, p);
    if (!(det != 0.0)) return false;
    const double inv_det = A.div(1.0, det);
    const FormatVec3 s = subIn(A, toFormat(A, ray.org), v0);
    const double u = A.mul(dotIn(A, s, p), inv_det);
    if (!(u >= 0.0 && u <= 1.0)) return false;
    const FormatVec3 q = crossIn(A, s, e1);
    const double v = A.mul(dotIn(A, dir, q), inv_det);
    if (!(v >= 0.0 && A.add(u, v) <= 1.0)) return false;
    const double t = A.mul(dotIn(A, e2, q), inv_det);
    if (!(t >= 0.0)) return false;
    out.t = float(t);
    out.u = float(u);
    out.v = float(v);
    return true;
}

/// intersectUnitTriangle in the format (the record's matrix converted to the format).
inline bool intersectUnitTriangleInFormat(const FormatArith& A, const Ray& ray,
                                          const UnitTriangleRecord& rec, TriangleCandidate& out) {
    const FormatVec3 o = toFormat(A, ray.org), d = toFormat(A, ray.dir);
    // Row i of the matrix applied to a point (with the translation) and to a direction.
    auto point = [&](int i) {
        return A.add(A.add(A.add(A.mul(A.in(rec.m[i][0]), o.x), A.mul(A.in(rec.m[i][1]), o.y)),
                           A.mul(A.in(rec.m[i][2]), o.z)),
                     A.in(rec.m[i][3]));
    };
    auto direction = [&](int i) {
        return A.add(A.add(A.mul(A.in(rec.m[i][0]), d.x), A.mul(A.in(rec.m[i][1]), d.y)),
                     A.mul(A.in(rec.m[i][2]), d.z));
    };
    const double oz = point(2), dz = direction(2);
    if (!(dz != 0.0)) return false;
    const double t = A.div(-oz, dz);
    if (!(t >= 0.0)) return false;
    const double u = A.add(point(0), A.mul(t, direction(0)));
    if (!(u >= 0.0)) return false;
    const double v = A.add(point(1), A.mul(t, direction(1)));
    if (!(v >= 0.0 && A.add(u, v) <= 1.0)) return false;
    out.t = float(t);
    out.u = float(u);
    out.v = float(v);
    return true;
}

}  // namespace rtsim
