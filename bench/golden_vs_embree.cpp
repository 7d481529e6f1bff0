// golden_vs_embree: primary-ray throughput of the golden kd-tree tracer against Embree 3
// (rtcIntersect1 and rtcIntersect16 on 4x4 pixel packets), on the same rays of the same
// scenes, with one thread and with all threads. Prints a table and optionally writes JSON.
//
//   golden_vs_embree [--scene NAME|FILE]... [--width 1024 --height 768] [--threads N]
//                    [--repeat R] [--tessellation L] [--kernel sse2|avx2] [--json FILE]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench/embree_tracer.h"
#include "datapath/camera.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/scene.h"

namespace rtsim {
namespace {

/// Side of the square pixel packets given to rtcIntersect16.
constexpr int kPacketSide = 4;

/// Command-line options.
struct BenchArgs {
    std::vector<std::string> scenes;  ///< built-in names or scene files
    int width = 1024;
    int height = 768;
    int threads = 0;       ///< 0 = all hardware threads
    int repeat = 3;        ///< timed runs per measurement; the median is reported
    int tessellation = 1;  ///< NFF sphere/cone tessellation level (LoadOptions)
    std::string json;      ///< JSON output file, empty for none
    std::string kernel;    ///< golden packet kernel (sse2, avx2); empty: the tracer's choice
};

/// What one tracer did over one frame: hits (for the sanity check) and the median time.
struct Timing {
    uint64_t hits = 0;
    double seconds = 0.0;  ///< median wall time of one frame
    double mrays(uint64_t rays) const {
        return seconds > 0.0 ? double(rays) / seconds * 1e-6 : 0.0;
    }
};

/// The measurements of one scene at one thread count.
struct Row {
    std::string scene;
    uint64_t triangles = 0;
    double kd_build_s = 0.0;
    double bvh_build_s = 0.0;
    int threads = 1;
    uint64_t rays = 0;
    Timing golden, golden_packet, embree1, embree16;  ///< golden_packet: intersectPacket
    uint64_t prim_disagreements = 0;    ///< pixels where golden and Embree-1 report other prims
    uint64_t hit_disagreements = 0;     ///< pixels where one hits and the other misses
    uint64_t packet_disagreements = 0;  ///< pixels where Embree-16 and Embree-1 differ
    uint64_t golden_packet_disagreements = 0;  ///< pixels where golden's packets and rays differ
};

/// The default scenes: the built-in scalable scene nearest to 1M triangles and SPD balls.
std::vector<std::string> defaultScenes() {
    std::vector<std::string> out;
    std::vector<std::string> names = builtinSceneNames();
    auto has = [&](const std::string& n) {
        return std::find(names.begin(), names.end(), n) != names.end();
    };
    // "terrain:708" is a 708x708 height field of 2 * 707^2 ~= 1.0M triangles.
    if (has("terrain")) out.push_back("terrain:708");
    out.push_back((std::filesystem::path(RTSIM_SHARED_SCENES) / "nff" / "balls.nff").string());
    return out;
}

/// Runs body(worker) on `threads` threads (worker 0 on the calling thread).
void runThreads(int threads, const std::function<void(int)>& body) {
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(body, i);
    body(0);
    for (std::thread& t : pool) t.join();
}

/// Median wall time of `repeat` runs of `frame` (after one untimed warm-up run).
double medianSeconds(int repeat, const std::function<void()>& frame) {
    frame();
    std::vector<double> times;
    for (int i = 0; i < repeat; ++i) {
        auto start = std::chrono::steady_clock::now();
        frame();
        times.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(times.begin(), times.end());
    return times[times.size() / 2];
}

/// Times a per-ray tracer over all pixels, rows handed out dynamically to the threads.
template <typename TraceFn>
Timing timeScalar(const std::vector<Ray>& rays, int width, int height, int threads, int repeat,
                  std::vector<uint32_t>& prims, TraceFn trace) {
    prims.assign(rays.size(), kNoHit);
    Timing t;
    t.seconds = medianSeconds(repeat, [&] {
        std::atomic<int> next_row{0};
        runThreads(threads, [&](int) {
            for (int y = next_row++; y < height; y = next_row++)
                for (int x = 0; x < width; ++x) {
                    size_t i = size_t(y) * size_t(width) + size_t(x);
                    prims[i] = trace(rays[i]);
                }
        });
    });
    t.hits =
        uint64_t(std::count_if(prims.begin(), prims.end(), [](uint32_t p) { return p != kNoHit; }));
    return t;
}

/// Times a packet tracer over kW x kH pixel packets, bands of kH rows handed out to the
/// threads. trace(rays, mask, hits) traces the packet's rays (row-major in the packet,
/// bit k of mask: ray k is in the frame) and writes hits[k].
template <int kW, int kH, typename Hit, typename TraceFn>
Timing timePackets(const std::vector<Ray>& rays, int width, int height, int threads, int repeat,
                   std::vector<uint32_t>& prims, TraceFn trace) {
    constexpr int kSize = kW * kH;
    prims.assign(rays.size(), kNoHit);
    int bands = (height + kH - 1) / kH;
    Timing t;
    t.seconds = medianSeconds(repeat, [&] {
        std::atomic<int> next_band{0};
        runThreads(threads, [&](int) {
            Ray packet[kSize];
            Hit hits[kSize];
            for (int band = next_band++; band < bands; band = next_band++) {
                int y0 = band * kH;
                for (int x0 = 0; x0 < width; x0 += kW) {
                    uint32_t mask = 0;
                    for (int k = 0; k < kSize; ++k) {
                        int x = x0 + k % kW, y = y0 + k / kW;
                        if (x < width && y < height) {
                            packet[k] = rays[size_t(y) * size_t(width) + size_t(x)];
                            mask |= 1u << k;
                        }
                    }
                    trace(packet, mask, hits);
                    for (int k = 0; k < kSize; ++k)
                        if ((mask >> k) & 1u) {
                            int x = x0 + k % kW, y = y0 + k / kW;
                            prims[size_t(y) * size_t(width) + size_t(x)] = hits[k].prim;
                        }
                }
            }
        });
    });
    t.hits =
        uint64_t(std::count_if(prims.begin(), prims.end(), [](uint32_t p) { return p != kNoHit; }));
    return t;
}

std::vector<Row> benchScene(const std::string& name, const BenchArgs& args, int all_threads) {
    LoadOptions lo;
    lo.tessellation = args.tessellation;
    std::fprintf(stderr, "loading %s ...\n", name.c_str());
    Scene scene = loadScene(name, lo);
    std::fprintf(stderr, "  %zu triangles; building kd-tree ...\n", scene.triangles.size());
    auto kd_start = std::chrono::steady_clock::now();
    KdTree tree = buildKdTree(scene.triangles);
    double kd_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - kd_start).count();
    std::fprintf(stderr, "  kd-tree %.2f s; building Embree BVH ...\n", kd_s);
    EmbreeTracer embree(scene);
    GoldenTracer golden(scene, tree, TriangleTestKind::Watertight);

    Camera cam =
        scene.camera ? *scene.camera : frameBounds(scene.bounds(), args.width, args.height);
    cam.width = args.width;
    cam.height = args.height;
    CameraBasis basis = makeCameraBasis(cam);
    std::vector<Ray> rays(size_t(args.width) * size_t(args.height));
    for (int y = 0; y < args.height; ++y)
        for (int x = 0; x < args.width; ++x)
            rays[size_t(y) * size_t(args.width) + size_t(x)] = primaryRay(basis, x, y);

    std::vector<int> thread_counts{1};
    if (all_threads > 1) thread_counts.push_back(all_threads);
    std::vector<Row> rows;
    for (int threads : thread_counts) {
        std::fprintf(stderr, "  tracing with %d thread(s) ...\n", threads);
        Row row;
        row.scene = scene.name;
        row.triangles = scene.triangles.size();
        row.kd_build_s = kd_s;
        row.bvh_build_s = embree.buildSeconds();
        row.threads = threads;
        row.rays = rays.size();
        std::vector<uint32_t> golden_prims, embree_prims, packet_prims, packet_golden_prims;
        row.golden = timeScalar(rays, args.width, args.height, threads, args.repeat, golden_prims,
                                [&](const Ray& r) { return golden.intersect(r).prim; });
        row.embree1 = timeScalar(rays, args.width, args.height, threads, args.repeat, embree_prims,
                                 [&](const Ray& r) { return embree.intersect1(r).prim; });
        row.embree16 = timePackets<kPacketSide, kPacketSide, EmbreeHit>(
            rays, args.width, args.height, threads, args.repeat, packet_prims,
            [&](const Ray* packet, uint32_t mask, EmbreeHit* hits) {
                embree.intersect16(packet, mask, hits);
            });
        constexpr int kGw = GoldenTracer::kPacketWidth, kGh = GoldenTracer::kPacketHeight;
        row.golden_packet = timePackets<kGw, kGh, Hit>(
            rays, args.width, args.height, threads, args.repeat, packet_golden_prims,
            [&](const Ray* packet, uint32_t mask, Hit* hits) {
                golden.intersectPacket(packet, mask, hits);
            });
        for (size_t i = 0; i < rays.size(); ++i) {
            if ((golden_prims[i] == kNoHit) != (embree_prims[i] == kNoHit))
                ++row.hit_disagreements;
            else if (golden_prims[i] != embree_prims[i])
                ++row.prim_disagreements;
        }
        for (size_t i = 0; i < rays.size(); ++i) {
            if (embree_prims[i] != packet_prims[i]) ++row.packet_disagreements;
            if (golden_prims[i] != packet_golden_prims[i]) ++row.golden_packet_disagreements;
        }
        rows.push_back(row);
    }
    return rows;
}

void printTable(const std::vector<Row>& rows) {
    std::printf("%-12s %9s %8s %8s %3s %9s %9s %9s %9s %7s %7s %7s %8s %8s %6s %6s %6s %6s\n",
                "scene", "triangles", "kd_s", "bvh_s", "thr", "golden", "goldenP", "embree1",
                "embree16", "g/e1", "gP/e1", "gP/e16", "hits_g", "hits_e", "d_hit", "d_prim",
                "d_e16", "d_gP");
    std::printf("%-12s %9s %8s %8s %3s %9s %9s %9s %9s %7s %7s %7s %8s %8s %6s %6s %6s %6s\n",
                "", "", "", "", "", "Mrays/s", "Mrays/s", "Mrays/s", "Mrays/s", "", "", "", "",
                "", "", "", "", "");
    for (const Row& r : rows) {
        double g = r.golden.mrays(r.rays), gp = r.golden_packet.mrays(r.rays),
               e1 = r.embree1.mrays(r.rays), e16 = r.embree16.mrays(r.rays);
        std::printf(
            "%-12s %9llu %8.2f %8.2f %3d %9.2f %9.2f %9.2f %9.2f %7.3f %7.3f %7.3f %8llu %8llu "
            "%6llu %6llu %6llu %6llu\n",
            r.scene.c_str(), (unsigned long long)r.triangles, r.kd_build_s, r.bvh_build_s,
            r.threads, g, gp, e1, e16, e1 > 0 ? g / e1 : 0.0, e1 > 0 ? gp / e1 : 0.0,
            e16 > 0 ? gp / e16 : 0.0, (unsigned long long)r.golden.hits,
            (unsigned long long)r.embree1.hits, (unsigned long long)r.hit_disagreements,
            (unsigned long long)r.prim_disagreements, (unsigned long long)r.packet_disagreements,
            (unsigned long long)r.golden_packet_disagreements);
    }
}

void printLegend() {
    std::printf(
        "kd_s / bvh_s: build wall time of the golden SAH kd-tree / the Embree BVH "
        "(Embree builds with all TBB threads)\n"
        "golden / goldenP / embree1 / embree16: primary rays per second (GoldenTracer::intersect, "
        "GoldenTracer::intersectPacket on %dx%d pixels, rtcIntersect1, rtcIntersect16 on 4x4 "
        "pixels)\n"
        "g/e1, gP/e1, gP/e16: golden throughput over Embree's; hits_g / hits_e: rays that hit; "
        "d_hit: hit/miss differences golden vs embree1; d_prim: both hit, other "
        "triangle id; d_e16: embree16 vs embree1 differences; d_gP: golden packets vs golden "
        "differences\n",
        GoldenTracer::kPacketWidth, GoldenTracer::kPacketHeight);
}

void writeJson(const std::vector<Row>& rows, const BenchArgs& args, const std::string& path) {
    nlohmann::json j;
    j["width"] = args.width;
    j["height"] = args.height;
    j["repeat"] = args.repeat;
    j["tessellation"] = args.tessellation;
    j["packet_kernel"] = packetKernelName(packetKernel());
    j["triangle_test"] = triangleTestName(TriangleTestKind::Watertight);
    j["rows"] = nlohmann::json::array();
    for (const Row& r : rows) {
        auto timing = [&](const Timing& t) {
            return nlohmann::json{
                {"seconds", t.seconds}, {"mrays_per_s", t.mrays(r.rays)}, {"hits", t.hits}};
        };
        j["rows"].push_back(
            {{"scene", r.scene},
             {"triangles", r.triangles},
             {"kd_build_s", r.kd_build_s},
             {"bvh_build_s", r.bvh_build_s},
             {"threads", r.threads},
             {"rays", r.rays},
             {"golden", timing(r.golden)},
             {"embree1", timing(r.embree1)},
             {"embree16", timing(r.embree16)},
             {"golden_over_embree1", r.golden.mrays(r.rays) / r.embree1.mrays(r.rays)},
             {"golden_over_embree16", r.golden.mrays(r.rays) / r.embree16.mrays(r.rays)},
             {"golden_packet", timing(r.golden_packet)},
             {"golden_packet_over_embree1",
              r.golden_packet.mrays(r.rays) / r.embree1.mrays(r.rays)},
             {"golden_packet_over_embree16",
              r.golden_packet.mrays(r.rays) / r.embree16.mrays(r.rays)},
             {"golden_packet_disagreements", r.golden_packet_disagreements},
             {"hit_disagreements", r.hit_disagreements},
             {"prim_disagreements", r.prim_disagreements},
             {"packet_disagreements", r.packet_disagreements}});
    }
    // Written under a temporary name and renamed, so a partial file never looks complete.
    std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) throw std::runtime_error(path + ": cannot open for writing");
        out << j.dump(2) << "\n";
        if (!out) throw std::runtime_error(path + ": write failed");
    }
    std::filesystem::rename(tmp, path);
}

}  // namespace
}  // namespace rtsim

int main(int argc, char** argv) {
    using namespace rtsim;
    BenchArgs args;
    CLI::App app{"Primary-ray throughput: golden kd-tree tracer vs Embree 3"};
    app.add_option("--scene", args.scenes,
                   "scene file or built-in name (repeatable); default: terrain:708 and "
                   "SPD balls.nff");
    app.add_option("--width", args.width, "image width in pixels")->check(CLI::PositiveNumber);
    app.add_option("--height", args.height, "image height in pixels")->check(CLI::PositiveNumber);
    app.add_option("--threads", args.threads, "threads of the multi-threaded runs, 0 = all")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--repeat", args.repeat, "timed runs per measurement (median reported)")
        ->check(CLI::PositiveNumber);
    app.add_option("--tessellation", args.tessellation, "NFF sphere/cone tessellation level")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--json", args.json, "write the results as JSON to this file");
    app.add_option("--kernel", args.kernel,
                   "SIMD kernel of the golden packets: sse2 or avx2 (default: the widest the "
                   "processor has)")
        ->check(CLI::IsMember({"sse2", "avx2"}));
    CLI11_PARSE(app, argc, argv);
    try {
        if (!args.kernel.empty())
            setPacketKernel(args.kernel == "avx2" ? PacketKernel::Avx2 : PacketKernel::Sse2);
        if (args.scenes.empty()) args.scenes = defaultScenes();
        int all_threads = args.threads > 0 ? args.threads
                                           : int(std::max(1u, std::thread::hardware_concurrency()));
        std::vector<Row> rows;
        for (const std::string& s : args.scenes) {
            std::vector<Row> r = benchScene(s, args, all_threads);
            rows.insert(rows.end(), r.begin(), r.end());
        }
        std::printf("%dx%d primary rays, median of %d, triangle test watertight, golden packet "
                    "kernel %s\n",
                    args.width, args.height, args.repeat, packetKernelName(packetKernel()));
        printTable(rows);
        printLegend();
        // Sanity: the tracers saw the same frame. Ties between triangles at a shared edge
        // may pick other ids (d_prim); a hit/miss difference beyond 0.01% means a bug.
        bool sane = true;
        for (const Row& r : rows) {
            if (r.hit_disagreements * 10000 > r.rays || r.packet_disagreements != 0 ||
                r.golden_packet_disagreements != 0) {
                std::printf(
                    "WARNING: %s (%d threads): %llu hit/miss, %llu Embree packet and %llu "
                    "golden packet disagreements\n",
                    r.scene.c_str(), r.threads, (unsigned long long)r.hit_disagreements,
                    (unsigned long long)r.packet_disagreements,
                    (unsigned long long)r.golden_packet_disagreements);
                sane = false;
            }
        }
        if (sane)
            std::printf(
                "sanity: golden and Embree agree on hit/miss for >= 99.99%% of rays; "
                "rtcIntersect16 equals rtcIntersect1 and golden's packets its single rays on "
                "every ray\n");
        if (!args.json.empty()) writeJson(rows, args, args.json);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "golden_vs_embree: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
