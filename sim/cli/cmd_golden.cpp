// `rtsim golden [SCENE] --out DIR`: render a frame with the golden model and write the image,
// the AOVs, the camera, the effects, kd-tree statistics and timings.
#include <chrono>
#include <optional>
#include <cstdio>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "golden/tracer.h"
#include "scene/animation.h"
#include "scene/effects.h"
#include "scene/instanced_tree.h"
#include "scene/kdtree.h"
#include "scene/memory_image.h"
#include "sim/cli/cli_commands.h"
#include "sim/util/image_io.h"
#include "sim/util/output_files.h"
#include "sim/util/progress.h"
#include "sim/run/scene_json.h"

namespace rtsim {

namespace {

struct GoldenArgs {
    SceneArgs scene;
    std::string out = "out/golden";
    int threads = 0;
    int max_depth = 5;
    bool aov = false;
    bool two_level = false;
    int frames = 0;             ///< > 0: render a sequence of this many frames
    double frame_time = 1.0 / 24.0;  ///< seconds between frames of a sequence
    std::string test = "watertight";
};

std::string summaryText(const nlohmann::json& j) {
    std::ostringstream s;
    const auto& cam = j["camera"];
    s << "golden render of " << j["scene"]["name"].get<std::string>() << " ("
      << j["scene"]["source"].get<std::string>() << ")\n";
    s << "  triangles        " << j["scene"]["triangles"] << "\n";
    s << "  camera           " << cam["width"] << "x" << cam["height"] << ", from " << cam["from"]
      << " at " << cam["at"] << ", fov_y " << cam["fov_y"] << " (" << j["camera_origin"].get<std::string>()
      << ")\n";
    std::string fx;
    for (const auto& n : j["effects"]["list"]) fx += (fx.empty() ? "" : ", ") + n.get<std::string>();
    s << "  effects          " << fx << "; max depth " << j["effects"]["max_depth"] << "\n";
    const auto& kd = j["kdtree"];
    char line[512];
    std::snprintf(line, sizeof line,
                  "  kd-tree          %llu nodes, %llu leaves (%llu empty), depth %u, %.2f tris/leaf, "
                  "%.2f refs/tri, SAH %.2f, %s in %.3f s\n",
                  (unsigned long long)kd["nodes"].get<uint64_t>(), (unsigned long long)kd["leaves"].get<uint64_t>(),
                  (unsigned long long)kd["empty_leaves"].get<uint64_t>(), kd["max_depth"].get<unsigned>(),
                  kd["avg_triangles_per_leaf"].get<double>(), kd["references_per_triangle"].get<double>(),
                  kd["sah_cost"].get<double>(),
                  kd.value("cache", "off") == "hit" ? "from the cache" : "built",
                  kd["build_seconds"].get<double>());
    s << line;
    if (j.contains("two_level")) {
        const auto& tl = j["two_level"];
        const auto& tr = j["traversal"];
        std::snprintf(line, sizeof line,
                      "  two-level        %zu objects, %llu instances (%llu triangles stored, "
                      "%llu flattened); top-level tree %llu nodes; built in %.3f s\n"
                      "                   memory image %.2f MiB (flattened %.2f MiB)\n"
                      "                   per frame: %llu top-level steps, %llu instance visits\n",
                      tl["objects"].size(), (unsigned long long)tl["instances"].get<uint64_t>(),
                      (unsigned long long)tl["stored_triangles"].get<uint64_t>(),
                      (unsigned long long)tl["flattened_triangles"].get<uint64_t>(),
                      (unsigned long long)tl["top_level"]["nodes"].get<uint64_t>(),
                      tl["build_seconds"].get<double>(),
                      tl["memory_image"]["total_bytes"].get<double>() / (1024.0 * 1024.0),
                      j["memory_image"]["total_bytes"].get<double>() / (1024.0 * 1024.0),
                      (unsigned long long)tr.value("top_level_steps", uint64_t(0)),
                      (unsigned long long)tr.value("instance_visits", uint64_t(0)));
        s << line;
    }
    std::string sections;
    for (const auto& sec : j["memory_image"]["sections"]) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%s%s %.1f KiB", sections.empty() ? "" : ", ",
                      sec["name"].get<std::string>().c_str(), sec["bytes"].get<double>() / 1024.0);
        sections += buf;
    }
    std::snprintf(line, sizeof line, "  memory image     %.2f MiB: ",
                  j["memory_image"]["total_bytes"].get<double>() / (1024.0 * 1024.0));
    s << line << sections << "\n";
    const auto& r = j["rays"];
    const auto& t = j["timing"];
    std::snprintf(line, sizeof line,
                  "  rays             %llu primary, %llu shadow, %llu reflection, %llu refraction\n",
                  (unsigned long long)r["primary"].get<uint64_t>(), (unsigned long long)r["shadow"].get<uint64_t>(),
                  (unsigned long long)r["reflection"].get<uint64_t>(), (unsigned long long)r["refraction"].get<uint64_t>());
    s << line;
    const auto& rpt = j["rays_per_second_per_thread"];
    std::snprintf(line, sizeof line,
                  "  render           %.3f s on %d threads: %.2f Mrays/s in all\n"
                  "  per thread       Mrays/s primary %.2f, shadow %.2f, reflection %.2f, refraction %.2f"
                  " (trace time only)\n",
                  t["render_seconds"].get<double>(), j["threads"].get<int>(),
                  j["rays_per_second"]["total"].get<double>() * 1e-6,
                  rpt["primary"].get<double>() * 1e-6, rpt["shadow"].get<double>() * 1e-6,
                  rpt["reflection"].get<double>() * 1e-6, rpt["refraction"].get<double>() * 1e-6);
    s << line;
    std::snprintf(line, sizeof line, "  timing           load %.3f s, build %.3f s, render %.3f s\n",
                  t["load_seconds"].get<double>(), t["build_seconds"].get<double>(),
                  t["render_seconds"].get<double>());
    s << line;
    s << "  wrote            ";
    for (const auto& f : j["files"]) s << f.get<std::string>() << " ";
    s << "\n";
    return s.str();
}

/// `--frames N`: frame k posed at T0 + k · frame_time (T0: --time, default 0;
/// scene/animation.h) and rendered. Each frame
/// obtains its tree again: the two-level form rebuilds only its top level (the objects' trees
/// are kept), the flattened form builds the whole kd-tree. Writes frame_KKKK.png / .exr,
/// sequence.json (per frame: time, rebuild and render seconds, rays, counters; totals) and
/// summary.txt.
int runGoldenSequence(const GoldenArgs& a, TriangleTestKind test) {
    PreparedScene p = prepareScene(a.scene);
    const Effects fx = analyzeEffects(p.scene, a.max_depth);
    GoldenOptions opt;
    opt.threads = a.threads;
    opt.max_depth = a.max_depth;
    opt.test = test;
    std::optional<InstancedTree> instanced;
    ensureDirectory(a.out);
    nlohmann::json frames = nlohmann::json::array();
    double rebuild_total = 0.0, render_total = 0.0;
    RayCounts rays_total;
    std::vector<std::string> files;
    ProgressBar bar("golden " + p.scene.name + " x" + std::to_string(a.frames));
    for (int k = 0; k < a.frames; ++k) {
        const double time = a.scene.time.value_or(0.0) + double(k) * a.frame_time;
        const Scene posed = poseScene(p.scene, time);
        double rebuild = 0.0;
        GoldenImage img;
        if (a.two_level) {
            if (!instanced) {
                instanced = buildInstancedTree(posed);
                rebuild = instanced->build_seconds;
            } else {
                rebuild = updateInstances(*instanced, posed);
            }
            img = renderGolden(posed, *instanced, p.camera, fx, opt);
        } else {
            const KdTree tree = buildKdTree(posed.triangles);
            rebuild = tree.stats.build_seconds;
            img = renderGolden(posed, tree, p.camera, fx, opt);
        }
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d", k);
        writePng(a.out + "/" + name + ".png", img.width, img.height, img.rgb);
        writeExr(a.out + "/" + name + ".exr", img.width, img.height, img.rgb);
        files.push_back(std::string(name) + ".png");
        files.push_back(std::string(name) + ".exr");
        frames.push_back({{"frame", k}, {"time", time}, {"instances", posed.instances.size()},
                          {"triangles", posed.triangles.size()},
                          {"rebuild_seconds", rebuild}, {"render_seconds", img.seconds},
                          {"rays", toJson(img.rays)}, {"traversal", toJson(img.counters)}});
        rebuild_total += rebuild;
        render_total += img.seconds;
        rays_total += img.rays;
        bar.update(double(k + 1) / double(a.frames));
    }
    bar.finish();
    nlohmann::json j;
    j["command"] = "golden";
    j["scene"] = {{"name", p.scene.name}, {"source", p.scene.source},
                  {"objects", p.scene.objects.size()}, {"nodes", p.scene.nodes.size()},
                  {"animation_channels", p.scene.animations.size()},
                  {"animation_end", animationEnd(p.scene)}, {"warnings", p.scene.warnings}};
    j["camera"] = toJson(p.camera);
    j["effects"] = toJson(fx);
    j["triangle_test"] = triangleTestName(test);
    j["two_level"] = a.two_level;
    j["threads"] = a.threads;
    j["sequence"] = {{"frames", a.frames}, {"frame_time", a.frame_time}, {"per_frame", frames},
                     {"totals", {{"rebuild_seconds", rebuild_total},
                                 {"render_seconds", render_total},
                                 {"rays", toJson(rays_total)}}}};
    files.push_back("sequence.json");
    files.push_back("summary.txt");
    j["files"] = files;
    std::ostringstream text;
    char line[256];
    std::snprintf(line, sizeof line,
                  "golden sequence of %s: %d frames, %.4g s apart (%zu animation channels, last "
                  "key at %.4g s), %s\n",
                  p.scene.name.c_str(), a.frames, a.frame_time, p.scene.animations.size(),
                  animationEnd(p.scene), a.two_level ? "two-level" : "flattened");
    text << line;
    std::snprintf(line, sizeof line,
                  "  per frame        rebuild %.4f s, render %.4f s (mean); %llu rays in all\n",
                  rebuild_total / a.frames, render_total / a.frames,
                  (unsigned long long)rays_total.total());
    text << line << "  wrote            " << a.out << "/frame_*.png, .exr, sequence.json\n";
    writeFileAtomic(a.out + "/sequence.json", j.dump(2) + "\n");
    writeFileAtomic(a.out + "/summary.txt", text.str());
    std::fputs(text.str().c_str(), stdout);
    return 0;
}

int runGolden(const GoldenArgs& a) {
    auto test = parseTriangleTest(a.test);
    if (!test) throw std::runtime_error("--test: expected watertight, moller-trumbore or unit-triangle, got '" + a.test + "'");
    if (a.frames > 0) return runGoldenSequence(a, *test);
    FrameSetup setup = setupFrame(a.scene, a.max_depth, *test, FrameUse::Golden);
    const PreparedScene& p = setup.prepared;
    const Effects& fx = setup.effects;
    const KdTree& tree = setup.tree;
    // The chip's DRAM contents for this scene: reported here so that a user sees what the
    // chip will read (bytes per section) before simulating it.
    nlohmann::json image_json = toJson(setup.image);
    const double image_seconds = setup.image_seconds;
    setup.image = MemoryImage{};  // the golden model renders from the scene and tree

    GoldenOptions opt;
    opt.threads = a.threads;
    opt.max_depth = a.max_depth;
    opt.aov = a.aov;
    opt.test = *test;
    ProgressBar bar("golden " + p.scene.name);
    opt.progress = [&](double f) { bar.update(f); };
    std::optional<InstancedTree> instanced;
    if (a.two_level) instanced = buildInstancedTree(p.scene);
    GoldenImage img = instanced ? renderGolden(p.scene, *instanced, p.camera, fx, opt)
                                : renderGolden(p.scene, tree, p.camera, fx, opt);
    bar.finish();

    ensureDirectory(a.out);
    std::vector<std::string> files = {"image.png", "image.exr"};
    writePng(a.out + "/image.png", img.width, img.height, img.rgb);
    writeExr(a.out + "/image.exr", img.width, img.height, img.rgb);
    if (a.aov) {
        writeAovExr(a.out + "/aov.exr", img.width, img.height, img.z, img.normal, img.primid);
        files.push_back("aov.exr");
    }
    files.push_back("golden.json");
    files.push_back("summary.txt");

    auto per_second = [](uint64_t n, double s) { return s > 0.0 ? double(n) / s : 0.0; };
    nlohmann::json j;
    j["command"] = "golden";
    j["scene"] = {{"name", p.scene.name}, {"source", p.scene.source},
                  {"triangles", p.scene.triangles.size()}, {"load_stats", toJson(p.scene.stats)},
                  {"warnings", p.scene.warnings}};
    j["camera"] = toJson(p.camera);
    j["camera_origin"] = p.camera_origin;
    j["effects"] = toJson(fx);
    j["triangle_test"] = triangleTestName(*test);
    j["kdtree"] = toJson(tree.stats);
    j["memory_image"] = image_json;
    j["rays"] = toJson(img.rays);
    j["traversal"] = toJson(img.counters);
    if (instanced) {
        j["two_level"] = toJson(p.scene, *instanced);
        j["two_level"]["memory_image"] = toJson(buildInstancedMemoryImage(
            p.scene, *instanced, recordKindFor(*test), p.camera.width, p.camera.height));
    }
    j["threads"] = img.threads_used;
    j["timing"] = {{"load_seconds", p.load_seconds}, {"build_seconds", tree.stats.build_seconds},
                   {"image_seconds", image_seconds}, {"render_seconds", img.seconds}};
    // Total: all rays over the render's wall time (all threads). By kind: rays over the time
    // spent tracing that kind (traversal + intersection, summed over threads), i.e. the rate
    // of one thread on that kind.
    const RayTimes& ts = img.trace_seconds;
    j["rays_per_second"] = {{"total", per_second(img.rays.total(), img.seconds)}};
    j["rays_per_second_per_thread"] = {{"primary", per_second(img.rays.primary, ts.primary)},
                                       {"shadow", per_second(img.rays.shadow, ts.shadow)},
                                       {"reflection", per_second(img.rays.reflection, ts.reflection)},
                                       {"refraction", per_second(img.rays.refraction, ts.refraction)}};
    j["trace_seconds"] = {{"primary", ts.primary}, {"shadow", ts.shadow},
                          {"reflection", ts.reflection}, {"refraction", ts.refraction}};
    j["files"] = files;
    std::string text = summaryText(j);
    writeFileAtomic(a.out + "/golden.json", j.dump(2) + "\n");
    writeFileAtomic(a.out + "/summary.txt", text);
    std::fputs(text.c_str(), stdout);
    return 0;
}

}  // namespace

void registerGoldenCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<GoldenArgs>();
    CLI::App* cmd = app.add_subcommand("golden", "render a frame with the golden reference tracer");
    addSceneOptions(*cmd, a->scene, true);
    cmd->add_option("--out", a->out, "output directory")->capture_default_str();
    cmd->add_option("--threads", a->threads, "worker threads (0 = all cores)")
        ->check(CLI::Range(0, 1024))->capture_default_str();
    cmd->add_option("--max-depth", a->max_depth, "bound on the ray tree depth (1 = primary only)")
        ->check(CLI::Range(1, 64))->capture_default_str();
    cmd->add_option("--test", a->test, "ray/triangle test: watertight, moller-trumbore, unit-triangle")
        ->capture_default_str();
    cmd->add_flag("--aov", a->aov, "also write aov.exr with Z, N.x N.y N.z and primid");
    cmd->add_option("--frames", a->frames,
                    "render a sequence of N frames of the scene's animation (0: one frame)")
        ->check(CLI::Range(0, 100000))->capture_default_str();
    cmd->add_option("--frame-time", a->frame_time, "seconds between the frames of a sequence")
        ->check(CLI::Range(0.0, 1e6))->capture_default_str();
    cmd->add_flag("--two-level", a->two_level,
                  "trace the two-level form: objects' kd-trees under a top-level tree of "
                  "instances (rtsim run simulates such scenes two-level by default)");
    cmd->callback([a, &exit_status] { exit_status = runGolden(*a); });
}

}  // namespace rtsim
