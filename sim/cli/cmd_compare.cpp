// `rtsim compare A B`: image difference metrics and a difference map; the exit status says
// whether the images match (0 match, 1 differ, 2 error).
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "sim/cli/cli_commands.h"
#include "sim/util/image_compare.h"
#include "sim/util/image_io.h"
#include "sim/util/output_files.h"

namespace rtsim {

void registerCompareCommand(CLI::App& app, int& exit_status) {
    struct Args {
        std::string a, b, diff_out, json_out;
        double tolerance = 0.0;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "compare", "compare two images (RMSE, PSNR, max difference, differing pixels, bit-exact); "
                   "exit status 0 if they match within the tolerance, 1 if not");
    cmd->add_option("a", args->a, "first image (reference)")->required()->check(CLI::ExistingFile);
    cmd->add_option("b", args->b, "second image")->required()->check(CLI::ExistingFile);
    cmd->add_option("--tolerance", args->tolerance,
                    "a pixel differs if some channel differs by more than this (default 0: any "
                    "difference)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--out", args->diff_out, "write the difference map (PNG heat map) here");
    cmd->add_option("--json", args->json_out, "write the metrics as JSON here");
    cmd->callback([args, &exit_status] {
        LoadedImage a = readImage(args->a), b = readImage(args->b);
        ImageComparison c = compareImages(a, b, args->tolerance);
        std::printf("images            %s vs %s (%dx%d, %d channels compared)\n", args->a.c_str(),
                    args->b.c_str(), c.width, c.height, c.channels_compared);
        std::printf("bit-exact         %s\n", c.bit_exact ? "yes" : "no");
        std::printf("RMSE              %.6g\n", c.rmse);
        if (std::isinf(c.psnr_db))
            std::printf("PSNR              inf dB\n");
        else
            std::printf("PSNR              %.2f dB\n", c.psnr_db);
        std::printf("max |difference|  %.6g\n", c.max_abs_diff);
        std::printf("differing pixels  %llu of %llu (%.4f%%), tolerance %g\n",
                    (unsigned long long)c.differing_pixels,
                    (unsigned long long)(uint64_t(c.width) * uint64_t(c.height)),
                    100.0 * c.differing_fraction, c.tolerance);
        std::printf("result            %s\n", c.matches() ? "match" : "DIFFER");
        if (!args->diff_out.empty()) {
            writePng8(args->diff_out, c.width, c.height, c.diff_map);
            std::printf("difference map    %s\n", args->diff_out.c_str());
        }
        if (!args->json_out.empty()) {
            nlohmann::json j = {{"a", args->a}, {"b", args->b}, {"width", c.width},
                                {"height", c.height}, {"bit_exact", c.bit_exact}, {"rmse", c.rmse},
                                {"psnr_db", std::isinf(c.psnr_db) ? nlohmann::json("inf") : nlohmann::json(c.psnr_db)},
                                {"max_abs_diff", c.max_abs_diff}, {"differing_pixels", c.differing_pixels},
                                {"differing_fraction", c.differing_fraction},
                                {"tolerance", c.tolerance}, {"match", c.matches()}};
            writeFileAtomic(args->json_out, j.dump(2) + "\n");
        }
        exit_status = c.matches() ? 0 : 1;
    });
}

}  // namespace rtsim
