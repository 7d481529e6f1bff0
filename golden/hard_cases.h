// The hard-case suite of ray tracing robustness, runnable for any datapath formats and any
// triangle test: each case traces a few hundred rays through GoldenTracer (with its kd-tree,
// and against brute force with the same formats where a closest hit is compared) and says
// whether its property held. tests/hard_cases_formats_test.cpp asserts the guarantees below;
// `rtsim precision` prints the pass matrix.
//
// Cases and what "pass" means:
//   closed_mesh_near       random rays from inside a closed cube (at the origin) all hit it
//   closed_mesh_far        the same with the cube at (148376, 1234, -223423)
//   shared_edges_vertices  rays aimed exactly at shared edges and vertices all hit
//   degenerate_triangles   line and point triangles are never hit
//   axis_parallel_rays     axis rays: the tree gives brute force's hit, and every ray hits
//   origin_on_split_plane  origins on split planes: tree equals brute force, every ray hits
//   signed_zeros           +0 and -0 direction components give the same hit as each other
//                          and as brute force
//   coincident_triangles   duplicated triangles: the lowest id wins, tree equals brute force
//   nan_inf_rays           NaN / Inf / zero / inverted rays miss (tree, any-hit, brute force)
//   secondary_self_hit     rays leaving hit points of triangles at scales 1e-6 .. 1e6 (with
//                          offsetRayOrigin) never re-hit their own triangle
//   grazing_rays           rays at cos 1e-3 to a closed cube's faces, from inside, all hit
//   tiny_far_triangles     a closed cube of half-size 0.01 seen from 1e4 away: rays at it hit
//   huge_coordinate_range  a closed cube of half-size 1e-3 inside one of half-size 1e5:
//                          rays from inside each hit it, and the tree equals brute force
// Every case also fails if a hit carries a NaN t, u or v.
//
// Guarantees (hardCaseGuaranteed; "resolves" = the format's range holds twice the case's
// largest coordinate and its step at the case's smallest feature is below 1/8 of it; for
// fixed point below feature^2 / 8, as the tests multiply two coordinate differences; the
// feature of grazing_rays is the ray's distance from the face, 4e-4):
//   case                                    watertight          moller-trumbore / unit
//   nan_inf_rays, degenerate_triangles,     every format        every format
//     signed_zeros
//   axis_parallel_rays, origin_on_split_    every format that resolves the scene (the
//     plane, coincident_triangles           conservative traversal loses no hit)
//   closed_mesh_near/far, shared_edges_     formats that        not guaranteed (not
//     vertices, grazing_rays, tiny_far_     resolve the case    watertight in any format)
//     triangles, huge_coordinate_range
//   secondary_self_hit                      float formats that  not guaranteed
//                                           resolve the case and
//                                           hold 4 x range^2
// (offsetRayOrigin moves the origin by binary32 ulps, and in a coarser intersection format by
// at least 8 of its steps at the point's largest coordinate; the tests' products of two
// coordinates must not overflow: fp32, fp24 and bf16 qualify at the case's 1.5e6, fp16 and
// e6m9 do not.) Everything else is measured, not promised.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "datapath/triangle_test.h"
#include "golden/tracer.h"

namespace rtsim {

/// The outcome of one hard case for one (formats, test) combination.
struct HardCaseResult {
    std::string name;       ///< the case (see the table above)
    bool pass = false;      ///< its property held for every ray
    uint64_t rays = 0;      ///< rays traced (closest-hit queries)
    uint64_t failures = 0;  ///< rays that broke the property
    uint64_t nan_hits = 0;  ///< hits with a NaN t, u or v
};

/// A scene of `triangles` with one default material.
Scene sceneOfTriangles(std::vector<Triangle> triangles);
/// Structure on every axis: an icosphere (radius 1 at (0.2, -0.1, 0.3), subdivision level
/// `sphere_level`) inside the closed cube [-2, 2]^3 of `cube_n` x `cube_n` quads a face.
Scene sphereInCubeScene(int cube_n, int sphere_level);

/// A triangle with collinear vertices (a segment in z = 0) and one with three equal vertices
/// at (0.25, -0.25, 0.125): degenerate in every format (the coordinates are exact in all).
Triangle degenerateLineTriangle();
Triangle degeneratePointTriangle();

/// Rays that must miss without entering traversal: NaN / Inf origin or direction, a zero
/// direction of either sign, NaN ends and tmin > tmax.
std::vector<Ray> untraceableRays();

/// The names of the cases, in the order runHardCases reports them.
const std::vector<std::string>& hardCaseNames();

/// Run every case with the datapaths in `formats` (nullopt: the chip's float datapath) and
/// the triangle test `test`. Deterministic (seeded rays); a few seconds at most per call.
std::vector<HardCaseResult> runHardCases(const std::optional<DatapathFormats>& formats,
                                         TriangleTestKind test);

/// Whether `case_name` is documented to pass with `formats` (nullopt: float) and `test`.
bool hardCaseGuaranteed(const std::string& case_name,
                        const std::optional<DatapathFormats>& formats, TriangleTestKind test);

}  // namespace rtsim
