#include "sim/study/precision_study.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "datapath/datapath_cost.h"
#include "sim/util/image_compare.h"
#include "sim/util/image_io.h"

namespace rtsim {
namespace {

constexpr TriangleTestKind kAllTests[] = {TriangleTestKind::Watertight,
                                          TriangleTestKind::MollerTrumbore,
                                          TriangleTestKind::UnitTriangle};

/// The datapaths of a format name: nullopt for "float" (the chip's), else both datapaths in the
/// format with conservative traversal.
std::optional<DatapathFormats> formatsOf(const std::string& name) {
    if (name == "float") return std::nullopt;
    return DatapathFormats::both(parseNumberFormat(name));
}

/// The frame as the 8-bit sRGB values of its PNG, scaled to [0, 1].
LoadedImage displayed(const GoldenImage& img) {
    LoadedImage out;
    out.width = img.width;
    out.height = img.height;
    out.channels = 3;
    out.channel_names = {"R", "G", "B"};
    out.pixels.reserve(img.rgb.size() * 3);
    for (const glm::vec3& c : img.rgb)
        for (int k = 0; k < 3; ++k) out.pixels.push_back(float(linearToSrgb8(c[k])) / 255.0f);
    return out;
}

GoldenImage render(const Scene& scene, const KdTree& tree, const Camera& camera,
                   const Effects& effects, const PrecisionOptions& o,
                   const std::optional<DatapathFormats>& formats) {
    GoldenOptions g;
    g.threads = o.threads;
    g.max_depth = o.max_depth;
    g.aov = true;  // primid: the primary visibility
    g.test = o.test;
    g.formats = formats;
    return renderGolden(scene, tree, camera, effects, g);
}

/// A relative change as a percentage ("+12.34%"), ">=" in front when it is a lower bound.
std::string percentCell(double fraction, bool lower_bound) {
    char cell[48];
    std::snprintf(cell, sizeof cell, "%s%+.2f%%", lower_bound ? ">=" : "", 100.0 * fraction);
    return cell;
}

/// The work cap in words.
std::string workCapText(double cap) {
    if (cap <= 0.0) return "none";
    char text[96];
    std::snprintf(text, sizeof text, "%gx the float datapath's steps + tests per ray", cap);
    return text;
}

uint64_t passes(const std::vector<HardCaseResult>& results) {
    uint64_t n = 0;
    for (const HardCaseResult& r : results) n += r.pass;
    return n;
}

}  // namespace

PrecisionStudy runPrecisionStudy(const Scene& scene, const KdTree& tree, const Camera& camera,
                                 const Effects& effects, const PrecisionOptions& options) {
    // Every name first: a typo fails before minutes of rendering.
    std::vector<std::optional<DatapathFormats>> formats;
    for (const std::string& name : options.formats) {
        formats.push_back(formatsOf(name));
        if (formats.back()) formats.back()->work_cap = options.work_cap;
    }

    PrecisionStudy study;
    study.scene = scene.name;
    study.width = camera.width;
    study.height = camera.height;
    study.test = options.test;
    study.work_cap = options.work_cap;
    DatapathFormats fp64 = DatapathFormats::both(NumberFormat::fp64());
    fp64.traversal.conservative = false;  // the exact reference: no widened intervals
    fp64.traversal.slack = kTraversalSlack;
    const GoldenImage ref = render(scene, tree, camera, effects, options, fp64);
    study.reference_steps = ref.counters.traversal_steps;
    study.reference_tests = ref.counters.intersection_tests;
    const LoadedImage ref_shown = displayed(ref);

    for (size_t i = 0; i < formats.size(); ++i) {
        PrecisionRow row;
        row.format = options.formats[i];
        const GoldenImage img = render(scene, tree, camera, effects, options, formats[i]);
        row.render_seconds = img.seconds;
        row.rays = img.rays.total();
        row.capped_rays = img.counters.capped_rays;
        const ImageComparison cmp = compareImages(ref_shown, displayed(img), 0.0);
        row.psnr_db = cmp.psnr_db;
        row.differing_pixels = cmp.differing_pixels;
        row.differing_fraction = cmp.differing_fraction;
        for (size_t p = 0; p < img.primid.size(); ++p)
            row.visibility_mismatches += img.primid[p] != ref.primid[p];
        row.traversal_steps = img.counters.traversal_steps;
        row.intersection_tests = img.counters.intersection_tests;
        auto extra = [](uint64_t n, uint64_t base) {
            return base ? double(n) / double(base) - 1.0 : 0.0;
        };
        row.extra_steps = extra(row.traversal_steps, study.reference_steps);
        row.extra_tests = extra(row.intersection_tests, study.reference_tests);
        const NumberFormat t = formats[i] ? formats[i]->traversal.format : NumberFormat::fp32();
        const bool conservative = formats[i] && formats[i]->traversal.conservative;
        row.traversal_area = relativeDatapathArea(kTraversalStepOps, t, conservative);
        row.intersection_area = relativeDatapathArea(
            triangleTestOps(options.test),
            formats[i] ? formats[i]->intersection : NumberFormat::fp32());
        if (options.hard_cases) {
            // The hard cases are the format's guarantees on tiny scenes: never capped.
            std::optional<DatapathFormats> uncapped = formats[i];
            if (uncapped) uncapped->work_cap = 0.0;
            for (TriangleTestKind k : kAllTests)
                row.hard_cases.push_back(runHardCases(uncapped, k));
        }
        study.rows.push_back(std::move(row));
    }
    return study;
}

std::string precisionTable(const PrecisionStudy& s) {
    std::ostringstream out;
    char line[512];
    std::snprintf(line, sizeof line,
                  "precision study of %s at %dx%d, %s test; reference: fp64 (%llu traversal steps, "
                  "%llu intersection tests); work cap: %s\n",
                  s.scene.c_str(), s.width, s.height, triangleTestName(s.test),
                  (unsigned long long)s.reference_steps, (unsigned long long)s.reference_tests,
                  workCapText(s.work_cap).c_str());
    out << line;
    out << "format          PSNR dB  differing px  visibility   extra steps   extra tests  "
           "area trav  area isect  hard cases wt/mt/ut  work cap hit\n";
    for (const PrecisionRow& r : s.rows) {
        std::string hard = "-";
        if (r.hard_cases.size() == 3) {
            const size_t n = r.hard_cases[0].size();
            hard = std::to_string(passes(r.hard_cases[0])) + "/" +
                   std::to_string(passes(r.hard_cases[1])) + "/" +
                   std::to_string(passes(r.hard_cases[2])) + " of " + std::to_string(n);
        }
        const std::string capped =
            r.capped() ? std::to_string(r.capped_rays) + " rays stopped" : "-";
        std::snprintf(line, sizeof line,
                      "%-14s %8.2f  %6llu %5.1f%%  %10llu  %12s  %12s  %9.2f  %10.2f"
                      "  %-19s  %s\n",
                      r.format.c_str(), r.psnr_db, (unsigned long long)r.differing_pixels,
                      100.0 * r.differing_fraction, (unsigned long long)r.visibility_mismatches,
                      percentCell(r.extra_steps, r.capped()).c_str(),
                      percentCell(r.extra_tests, r.capped()).c_str(), r.traversal_area,
                      r.intersection_area, hard.c_str(), capped.c_str());
        out << line;
    }
    for (const PrecisionRow& r : s.rows) {
        if (!r.capped()) continue;
        std::snprintf(line, sizeof line,
                      "work cap hit: %s: %llu of %llu rays stopped (%s): its extra steps and "
                      "tests are lower bounds (>=); its image and visibility figures include "
                      "the stopped rays' hits\n",
                      r.format.c_str(), (unsigned long long)r.capped_rays,
                      (unsigned long long)r.rays, workCapText(s.work_cap).c_str());
        out << line;
    }
    if (!s.rows.empty() && s.rows[0].hard_cases.size() == 3) {
        out << "\nhard-case matrix (+ pass, - fail; columns: watertight, moller-trumbore, "
               "unit-triangle)\n";
        std::snprintf(line, sizeof line, "%-24s", "case");
        out << line;
        for (const PrecisionRow& r : s.rows) {
            std::snprintf(line, sizeof line, " %-12s", r.format.c_str());
            out << line;
        }
        out << "\n";
        const std::vector<std::string>& names = hardCaseNames();
        for (size_t c = 0; c < names.size(); ++c) {
            std::snprintf(line, sizeof line, "%-24s", names[c].c_str());
            out << line;
            for (const PrecisionRow& r : s.rows) {
                std::string cell;
                for (const auto& per_test : r.hard_cases) cell += per_test[c].pass ? '+' : '-';
                std::snprintf(line, sizeof line, " %-12s", cell.c_str());
                out << line;
            }
            out << "\n";
        }
    }
    out << "\nPSNR and differing pixels: the 8-bit sRGB image against the fp64 render. area: "
           "multipliers ~ significand bits^2, adders ~ word bits, reciprocal = 2 multipliers, "
           "relative to the fp32 chip; conservative traversal counts both interval ends "
           "(datapath/datapath_cost.h).\n";
    return out.str();
}

nlohmann::json toJson(const PrecisionStudy& s) {
    nlohmann::json rows = nlohmann::json::array();
    for (const PrecisionRow& r : s.rows) {
        nlohmann::json hard = nlohmann::json::object();
        for (size_t k = 0; k < r.hard_cases.size(); ++k) {
            nlohmann::json cases = nlohmann::json::object();
            for (const HardCaseResult& c : r.hard_cases[k])
                cases[c.name] = {{"pass", c.pass}, {"rays", c.rays}, {"failures", c.failures},
                                 {"nan_hits", c.nan_hits},
                                 {"guaranteed", hardCaseGuaranteed(c.name, formatsOf(r.format),
                                                                   kAllTests[k])}};
            hard[triangleTestName(kAllTests[k])] = cases;
        }
        rows.push_back({{"format", r.format},
                        {"psnr_db", std::isinf(r.psnr_db) ? nlohmann::json("inf")
                                                          : nlohmann::json(r.psnr_db)},
                        {"differing_pixels", r.differing_pixels},
                        {"differing_fraction", r.differing_fraction},
                        {"visibility_mismatches", r.visibility_mismatches},
                        {"traversal_steps", r.traversal_steps},
                        {"intersection_tests", r.intersection_tests},
                        {"extra_traversal_steps", r.extra_steps},
                        {"extra_intersection_tests", r.extra_tests},
                        {"traversal_area_vs_fp32", r.traversal_area},
                        {"intersection_area_vs_fp32", r.intersection_area},
                        {"render_seconds", r.render_seconds},
                        {"rays", r.rays},
                        {"work_cap_hit", r.capped()},
                        {"capped_rays", r.capped_rays},
                        // With the cap hit, the work figures are lower bounds.
                        {"work_is_lower_bound", r.capped()},
                        {"hard_cases", hard}});
    }
    return {{"scene", s.scene},
            {"width", s.width},
            {"height", s.height},
            {"triangle_test", triangleTestName(s.test)},
            {"work_cap", s.work_cap > 0.0 ? nlohmann::json(s.work_cap) : nlohmann::json()},
            {"work_cap_meaning", "a ray of an emulated format is stopped after work_cap times "
                                 "the traversal steps + intersection tests of the chip's float "
                                 "datapath for the same ray (at least work_cap times the tree "
                                 "depth); null: no cap"},
            {"reference", {{"format", "fp64"},
                           {"traversal_steps", s.reference_steps},
                           {"intersection_tests", s.reference_tests}}},
            {"area_model", "multiplier ~ significand bits^2, adder ~ word bits, reciprocal = 2 "
                           "multipliers; relative to fp32; conservative traversal x2"},
            {"formats", rows}};
}

std::string precisionCsv(const PrecisionStudy& s) {
    std::ostringstream out;
    out << "format,psnr_db,differing_pixels,differing_fraction,visibility_mismatches,"
           "traversal_steps,intersection_tests,extra_traversal_steps,extra_intersection_tests,"
           "traversal_area,intersection_area,hard_watertight,hard_moller_trumbore,"
           "hard_unit_triangle,hard_cases,rays,capped_rays,work_cap_hit\n";
    for (const PrecisionRow& r : s.rows) {
        out << r.format << "," << (std::isinf(r.psnr_db) ? std::string("inf")
                                                         : std::to_string(r.psnr_db))
            << "," << r.differing_pixels << "," << r.differing_fraction << ","
            << r.visibility_mismatches << "," << r.traversal_steps << "," << r.intersection_tests
            << "," << r.extra_steps << "," << r.extra_tests << "," << r.traversal_area << ","
            << r.intersection_area;
        for (size_t k = 0; k < 3; ++k)
            out << "," << (k < r.hard_cases.size() ? std::to_string(passes(r.hard_cases[k])) : "");
        out << "," << hardCaseNames().size() << "," << r.rays << "," << r.capped_rays << ","
            << (r.capped() ? 1 : 0) << "\n";
    }
    return out.str();
}

}  // namespace rtsim
