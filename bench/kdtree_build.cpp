// kdtree_build: SAH kd-tree build throughput (million triangles per second) for each scene at
// each thread count, and a check that every thread count builds the identical tree (same
// kdTreeDigest). Prints a table (median and worst of --repeat builds) and optionally JSON.
//
//   kdtree_build [--scene NAME|FILE]... [--threads 1,2] [--repeat R] [--json FILE]
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench/bench_main.h"
#include "scene/kdtree.h"
#include "scene/loader.h"

namespace rtsim {
namespace {

int run(int argc, char** argv) {
    CLI::App app{"SAH kd-tree build throughput and thread-count identity"};
    std::vector<std::string> scenes;
    std::vector<int> threads{1, 2};
    int repeat = 3;
    std::string json_path;
    app.add_option("--scene", scenes, "built-in name or scene file (repeatable)");
    app.add_option("--threads", threads, "thread counts to build with")->delimiter(',');
    app.add_option("--repeat", repeat, "builds per scene and thread count")->check(CLI::Range(1, 100));
    app.add_option("--json", json_path, "also write the results as JSON");
    CLI11_PARSE(app, argc, argv);
    if (scenes.empty()) scenes = {"terrain:708", RTSIM_SHARED_SCENES "/nff/balls.nff"};

    nlohmann::json out = nlohmann::json::array();
    bool identical = true;
    std::printf("%-40s %10s %7s %12s %12s %10s  %s\n", "scene", "triangles", "threads",
                "median Mt/s", "worst Mt/s", "median s", "digest");
    for (const std::string& name : scenes) {
        const Scene scene = loadScene(name, LoadOptions{});
        uint64_t first_digest = 0;
        for (size_t ti = 0; ti < threads.size(); ++ti) {
            KdBuildParams params;
            params.threads = threads[ti];
            std::vector<double> secs;
            uint64_t digest = 0;
            for (int r = 0; r < repeat; ++r) {
                const KdTree tree = buildKdTree(scene.triangles, params);
                secs.push_back(tree.stats.build_seconds);
                const uint64_t d = kdTreeDigest(tree);
                if (r > 0 && d != digest) identical = false;
                digest = d;
            }
            if (ti == 0) first_digest = digest;
            if (digest != first_digest) identical = false;
            std::sort(secs.begin(), secs.end());
            const double median = secs[secs.size() / 2], worst = secs.back();
            const double n = double(scene.triangles.size());
            std::printf("%-40s %10zu %7d %12.3f %12.3f %10.3f  %016llx\n", name.c_str(),
                        scene.triangles.size(), threads[ti], n / median / 1e6, n / worst / 1e6,
                        median, (unsigned long long)digest);
            out.push_back({{"scene", name}, {"triangles", scene.triangles.size()},
                           {"threads", threads[ti]}, {"seconds", secs},
                           {"median_mtris_per_s", n / median / 1e6},
                           {"worst_mtris_per_s", n / worst / 1e6},
                           {"digest", std::to_string(digest)}});
        }
    }
    if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
    if (!identical) {
        std::fprintf(stderr, "kdtree_build: thread counts or repeats built different trees\n");
        return 1;
    }
    return 0;
}

}  // namespace
}  // namespace rtsim

int main(int argc, char** argv) { return rtsim::benchMain("kdtree_build", rtsim::run, argc, argv); }
