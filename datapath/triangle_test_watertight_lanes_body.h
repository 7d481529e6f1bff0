// The watertight test of one triangle against a register of rays (the lanes of Ops::V), bit
// for bit intersectWatertight's result in every lane: the body of intersectWatertight4
// (datapath/triangle_test_watertight_lanes.h) written once over the lanes' arithmetic Ops.
//
// No include guard, on purpose: a translation unit includes it once per instruction set, with
// RTSIM_LANES_ISA naming the namespace its template goes to (rtsim::sse2 here and in every
// file; rtsim::avx2 in golden/tracer_packets_avx2.cpp, after that file's target pragma, so
// that its template is compiled for AVX2 and no other file's is).
//
// Ops: kAllLanes (a bit per lane), set1(float), sub, mul, add, div, the comparison masks eq,
// lt, gt, unord (all ones where true), or_, and_, and bits(mask) (bit l for lane l), every
// one per lane.
#ifndef RTSIM_LANES_ISA
#error "define RTSIM_LANES_ISA (the namespace of this instruction set) before including"
#endif

namespace rtsim::RTSIM_LANES_ISA {

/// (p[k] - o) - s * p_kz: a vertex's sheared coordinate, as the scalar test forms it.
template <class Ops, class V>
RTSIM_FORCE_INLINE V watertightSheared(const glm::vec3& p, int k, V o, V s, V p_kz) {
    return Ops::sub(Ops::sub(Ops::set1(axisComponent(p, k)), o), Ops::mul(s, p_kz));
}

/// The two-sided watertight test of `tri` in the lanes of rays with shear constants sx, sy,
/// sz and permuted origins ox, oy, oz, sharing the permutation (kx, ky, kz): each lane's
/// candidate (t, u, v), the lanes that cross (`crossed`) and those whose float edge
/// functions hold an exact zero (`exact_zero`, never also crossed: the scalar test decides
/// them in double).
template <class Ops, class V>
RTSIM_FORCE_INLINE void intersectWatertightLanes(V sx, V sy, V sz, V ox, V oy, V oz, int kx,
                                                 int ky, int kz, const TriangleRecord& tri,
                                                 V& t, V& u_out, V& v_out, uint32_t& crossed,
                                                 uint32_t& exact_zero) {
    const V a_kz = Ops::sub(Ops::set1(axisComponent(tri.v0, kz)), oz);
    const V b_kz = Ops::sub(Ops::set1(axisComponent(tri.v1, kz)), oz);
    const V c_kz = Ops::sub(Ops::set1(axisComponent(tri.v2, kz)), oz);
    // (v[k] - o[k]) - s * v_kz, as the scalar test forms them.
    const V ax = watertightSheared<Ops>(tri.v0, kx, ox, sx, a_kz);
    const V ay = watertightSheared<Ops>(tri.v0, ky, oy, sy, a_kz);
    const V bx = watertightSheared<Ops>(tri.v1, kx, ox, sx, b_kz);
    const V by = watertightSheared<Ops>(tri.v1, ky, oy, sy, b_kz);
    const V cx = watertightSheared<Ops>(tri.v2, kx, ox, sx, c_kz);
    const V cy = watertightSheared<Ops>(tri.v2, ky, oy, sy, c_kz);
    const V u = Ops::sub(Ops::mul(cx, by), Ops::mul(cy, bx));
    const V v = Ops::sub(Ops::mul(ax, cy), Ops::mul(ay, cx));
    const V w = Ops::sub(Ops::mul(bx, ay), Ops::mul(by, ax));
    const V zero = Ops::set1(0.0f);
    const V zeros =
        Ops::or_(Ops::or_(Ops::eq(u, zero), Ops::eq(v, zero)), Ops::eq(w, zero));
    const V any_negative = Ops::or_(Ops::or_(Ops::lt(u, zero), Ops::lt(v, zero)), Ops::lt(w, zero));
    const V any_positive = Ops::or_(Ops::or_(Ops::gt(u, zero), Ops::gt(v, zero)), Ops::gt(w, zero));
    const V det = Ops::add(Ops::add(u, v), w);
    // !(det != 0) || isnan(det)
    const V bad_det = Ops::or_(Ops::eq(det, zero), Ops::unord(det, det));
    const V az = Ops::mul(sz, a_kz);
    const V bz = Ops::mul(sz, b_kz);
    const V cz = Ops::mul(sz, c_kz);
    const V t_scaled = Ops::add(Ops::add(Ops::mul(u, az), Ops::mul(v, bz)), Ops::mul(w, cz));
    // (det > 0 && t_scaled < 0) || (det < 0 && t_scaled > 0)
    const V behind = Ops::or_(Ops::and_(Ops::gt(det, zero), Ops::lt(t_scaled, zero)),
                              Ops::and_(Ops::lt(det, zero), Ops::gt(t_scaled, zero)));
    const V rcp_det = Ops::div(Ops::set1(1.0f), det);
    t = Ops::mul(t_scaled, rcp_det);
    u_out = Ops::mul(v, rcp_det);
    v_out = Ops::mul(w, rcp_det);
    const V rejected = Ops::or_(Ops::or_(Ops::and_(any_negative, any_positive), bad_det),
                                Ops::or_(behind, Ops::unord(t, t)));
    exact_zero = Ops::bits(zeros);
    crossed = ~Ops::bits(rejected) & ~exact_zero & Ops::kAllLanes;
}

}  // namespace rtsim::RTSIM_LANES_ISA
