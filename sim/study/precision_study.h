// What lower-precision arithmetic in the traversal and intersection datapaths does to a frame:
// the golden model renders the frame once per number format (both datapaths in that format,
// traversal conservative) and once in fp64 (the reference), and the study compares them:
// image error, primary visibility, extra traversal work, the hard-case pass matrix
// (golden/hard_cases.h) and the relative datapath area (datapath/datapath_cost.h). Every
// emulated format runs under a per-ray work cap (DatapathFormats::work_cap): a ray whose
// traversal steps + intersection tests would exceed that many times the float datapath's is
// stopped, and its format's row says so (capped_rays; its work figures are lower bounds).
// `rtsim precision` (sim/cli/cmd_precision.cpp) prints and writes it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datapath/camera.h"
#include "golden/hard_cases.h"
#include "golden/tracer.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/scene.h"

namespace rtsim {

/// The default work cap of the emulated formats (PrecisionOptions::work_cap).
inline constexpr double kDefaultPrecisionWorkCap = 16.0;

/// The study's inputs besides the frame.
struct PrecisionOptions {
    /// Formats to study: names of parseNumberFormat, or "float" (the chip's float datapath,
    /// bit for bit what the chip computes).
    std::vector<std::string> formats = {"float", "fp32", "fp24", "fp16", "bf16",
                                        "float:e6m9", "fixed:16.16"};
    TriangleTestKind test = TriangleTestKind::Watertight;  ///< triangle test of the renders
    int max_depth = 5;         ///< bound on the ray tree depth
    int threads = 0;           ///< render threads (0 = all cores; results do not depend on it)
    bool hard_cases = true;    ///< run the hard-case suite for every format and test
    /// Work cap of the emulated formats (DatapathFormats::work_cap; 0 = none): a ray is
    /// stopped after this many times the traversal steps + intersection tests of the chip's
    /// float datapath for it (at least this many times the tree depth). Not applied to
    /// "float" nor to the fp64 reference.
    double work_cap = kDefaultPrecisionWorkCap;
};

/// One format's figures against the fp64 reference render.
struct PrecisionRow {
    std::string format;                ///< its name ("float" or a NumberFormat name)
    double psnr_db = 0.0;              ///< PSNR of the 8-bit sRGB image, peak 1 (+inf if equal)
    uint64_t differing_pixels = 0;     ///< pixels whose 8-bit sRGB value differs
    double differing_fraction = 0.0;   ///< of all pixels
    uint64_t visibility_mismatches = 0;  ///< primary rays with another triangle, or hit vs miss
    uint64_t traversal_steps = 0;      ///< inner nodes visited, all rays of the frame
    uint64_t intersection_tests = 0;   ///< ray/triangle tests, all rays of the frame
    double extra_steps = 0.0;          ///< traversal_steps / reference - 1
    double extra_tests = 0.0;          ///< intersection_tests / reference - 1
    double traversal_area = 1.0;       ///< traversal step area relative to the fp32 chip's
    double intersection_area = 1.0;    ///< triangle test area relative to the fp32 chip's
    double render_seconds = 0.0;       ///< wall time of this render (emulation: slow)
    uint64_t rays = 0;                 ///< rays traced, all kinds
    /// Rays the work cap stopped. When non-zero, traversal_steps, intersection_tests and the
    /// extra work are lower bounds (the stopped rays' remaining work is not done), and the
    /// image and visibility figures include the stopped rays' hits (missed, or farther).
    uint64_t capped_rays = 0;
    bool capped() const { return capped_rays != 0; }
    /// Hard-case results for each triangle test (watertight, moller-trumbore, unit-triangle).
    std::vector<std::vector<HardCaseResult>> hard_cases;
};

/// The whole study: the reference's counts and a row per format.
struct PrecisionStudy {
    std::string scene;
    int width = 0, height = 0;
    TriangleTestKind test = TriangleTestKind::Watertight;
    double work_cap = 0.0;  ///< PrecisionOptions::work_cap (0 = none)
    uint64_t reference_steps = 0, reference_tests = 0;  ///< of the fp64 render
    std::vector<PrecisionRow> rows;
};

/// Run the study on one frame. Throws std::invalid_argument for an unknown format name.
PrecisionStudy runPrecisionStudy(const Scene& scene, const KdTree& tree, const Camera& camera,
                                 const Effects& effects, const PrecisionOptions& options);

/// The study as a text table (with the hard-case matrix and the cost model's one-line summary).
std::string precisionTable(const PrecisionStudy& study);
/// The study as JSON (every figure and every hard-case result).
nlohmann::json toJson(const PrecisionStudy& study);
/// One CSV row per format (the table's columns, hard cases as passes per test).
std::string precisionCsv(const PrecisionStudy& study);

}  // namespace rtsim
