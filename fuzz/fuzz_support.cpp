#include "fuzz/fuzz_support.h"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

#include "golden/tracer.h"
#include "scene/animation.h"
#include "scene/instanced_tree.h"
#include "sim/run/scene_setup.h"

namespace fs = std::filesystem;

namespace rtsim::fuzz {

namespace {

constexpr const char* kFileMarker = "#rtsim-fuzz-file ";

bool report_outcomes = false;

bool plainFileName(const std::string& n) {
    if (n.empty() || n.size() > 64 || n == "." || n == "..") return false;
    for (char c : n)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
    return true;
}

const std::string& scratchDir() {
    // Held for the whole process (never destroyed): the exit handler that removes the folder
    // runs after static destructors would have freed it.
    static const std::string* dir = [] {
        const char* tmp = std::getenv("TMPDIR");
        std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/rtsim-fuzz-XXXXXX";
        if (!mkdtemp(templ.data())) {
            std::perror("rtsim fuzz: mkdtemp");
            std::abort();
        }
        // The folder goes when the process ends normally; a crashed run leaves it for a look.
        std::atexit([] { std::error_code ec; fs::remove_all(scratchDir(), ec); });
        return new std::string(templ);
    }();
    return *dir;
}

}  // namespace

std::vector<InputFile> splitInput(const uint8_t* data, size_t size, const std::string& main_name) {
    const std::string all(reinterpret_cast<const char*>(data), size);
    std::vector<InputFile> files{{main_name, {}}};
    size_t pos = 0;
    while (true) {
        size_t at = all.find(kFileMarker, pos);
        while (at != std::string::npos && at != 0 && all[at - 1] != '\n') at = all.find(kFileMarker, at + 1);
        files.back().bytes = all.substr(pos, at == std::string::npos ? std::string::npos : at - pos);
        if (at == std::string::npos) break;
        const size_t name_start = at + std::char_traits<char>::length(kFileMarker);
        const size_t eol = all.find('\n', name_start);
        if (eol == std::string::npos) break;
        const std::string name = all.substr(name_start, eol - name_start);
        bool repeated = false;
        for (const auto& f : files) repeated = repeated || f.name == name;
        if (!plainFileName(name) || repeated) break;
        files.push_back({name, {}});
        pos = eol + 1;
    }
    return files;
}

std::string writeScratch(const std::vector<InputFile>& files) {
    const std::string& dir = scratchDir();
    for (const auto& e : fs::directory_iterator(dir)) fs::remove_all(e.path());
    for (const auto& f : files) {
        std::ofstream out(dir + "/" + f.name, std::ios::binary | std::ios::trunc);
        out.write(f.bytes.data(), std::streamsize(f.bytes.size()));
        if (!out) {
            std::fprintf(stderr, "rtsim fuzz: cannot write %s/%s\n", dir.c_str(), f.name.c_str());
            std::abort();
        }
    }
    return dir + "/" + files.front().name;
}

void setReportOutcomes(bool on) { report_outcomes = on; }

void expectAcceptedOrRefused(const std::function<void()>& parse) {
    try {
        parse();
        if (report_outcomes) std::fprintf(stderr, "  accepted\n");
    } catch (const std::runtime_error& e) {
        if (std::string(e.what()).empty()) {
            std::fprintf(stderr, "rtsim fuzz: a refusal without a message\n");
            std::abort();
        }
        if (report_outcomes) std::fprintf(stderr, "  refused: %s\n", e.what());
    }
}

void loadAndTraceScene(const std::string& path) {
    SceneArgs args;
    args.scene = path;
    args.width = 8;
    args.height = 8;
    args.kd_cache = false;
    args.load.tessellation = 0;  // NFF spheres and cones at 20 and 8 triangles: inputs stay small
    const int max_depth = 3;
    FrameSetup setup = setupFrame(args, max_depth, TriangleTestKind::Watertight, FrameUse::Golden);
    GoldenOptions opt;
    opt.threads = 1;
    opt.max_depth = max_depth;
    const GoldenImage img = renderGolden(setup.prepared.scene, setup.tree, setup.prepared.camera,
                                         setup.effects, opt);
    if (img.rgb.size() != 64) {
        std::fprintf(stderr, "rtsim fuzz: the golden frame has %zu pixels, not 64\n", img.rgb.size());
        std::abort();
    }
    // A scene with instances: its two-level form traced too, and if it is animated, posed at a
    // later time, the top level updated and traced again.
    const Scene& scene = setup.prepared.scene;
    if (scene.instances.empty()) return;
    InstancedTree it = buildInstancedTree(scene);
    renderGolden(scene, it, setup.prepared.camera, setup.effects, opt);
    if (!isAnimated(scene)) return;
    const Scene posed = poseScene(scene, 0.5 * animationEnd(scene) + 0.25);
    updateInstances(it, posed);
    renderGolden(posed, it, setup.prepared.camera, setup.effects, opt);
}

int fuzzSceneInput(const uint8_t* data, size_t size, const std::string& main_name, bool with_files) {
    const std::string path =
        writeScratch(with_files ? splitInput(data, size, main_name)
                                : std::vector<InputFile>{{main_name, std::string(reinterpret_cast<const char*>(data), size)}});
    expectAcceptedOrRefused([&] { loadAndTraceScene(path); });
    return 0;
}

}  // namespace rtsim::fuzz
