// `rtsim scene-info SCENE`: counts, bounds, materials, lights and effects of a scene.
#include <cstdio>
#include <iostream>

#include "scene/effects.h"
#include "sim/cli/cli_commands.h"
#include "sim/run/scene_json.h"

namespace rtsim {

void registerSceneInfoCommand(CLI::App& app, int& exit_status) {
    auto args = std::make_shared<SceneArgs>();
    auto json = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand("scene-info", "print a scene's counts, bounds, materials, "
                                                     "lights and effects");
    addSceneOptions(*cmd, *args, false);
    cmd->add_flag("--json", *json, "print JSON instead of text");
    cmd->callback([args, json, &exit_status] {
        PreparedScene p = prepareScene(*args);
        const Scene& s = p.scene;
        Effects fx = analyzeEffects(s);
        nlohmann::json j = sceneSummaryJson(s);
        j["effects"] = toJson(fx);
        j["objects"] = s.objects.size();
        j["instances"] = s.instances.size();
        if (*json) {
            std::cout << j.dump(2) << "\n";
            exit_status = 0;
            return;
        }
        Aabb b = s.bounds();
        std::printf("scene       %s (%s)\n", s.name.c_str(), s.source.c_str());
        std::printf("triangles   %zu (degenerate dropped: %llu, primitives skipped: %llu)\n",
                    s.triangles.size(), (unsigned long long)s.stats.degenerate_dropped,
                    (unsigned long long)s.stats.primitives_skipped);
        if (!s.instances.empty()) {
            size_t stored = 0;
            for (const SceneObject& o : s.objects) stored += o.triangles.size();
            std::printf("two-level   %zu objects (%zu triangles stored), %zu instances\n",
                        s.objects.size(), stored, s.instances.size());
        }
        if (!b.empty())
            std::printf("bounds      (%g, %g, %g) - (%g, %g, %g)\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x,
                        b.hi.y, b.hi.z);
        std::printf("materials   %zu\n", s.materials.size());
        for (const auto& m : j["materials"])
            std::printf("  %-24s %8llu tris  diffuse (%.3g %.3g %.3g)  refl %.3g  trans %.3g  ior %.3g%s\n",
                        m["name"].get<std::string>().c_str(),
                        (unsigned long long)m["triangles"].get<uint64_t>(),
                        m["diffuse"][0].get<double>(), m["diffuse"][1].get<double>(),
                        m["diffuse"][2].get<double>(), m["reflectivity"].get<double>(),
                        m["transmission"].get<double>(), m["ior"].get<double>(),
                        m["diffuse_texture"].get<int>() >= 0 ? "  textured" : "");
        std::printf("textures    %zu\n", s.textures.size());
        std::printf("lights      %zu\n", s.lights.size());
        for (const auto& l : j["lights"])
            std::printf("  %s\n", l.dump().c_str());
        if (s.camera)
            std::printf("camera      from (%g %g %g) at (%g %g %g) fov_y %g, %dx%d\n", s.camera->from.x,
                        s.camera->from.y, s.camera->from.z, s.camera->at.x, s.camera->at.y,
                        s.camera->at.z, s.camera->fov_y_deg, s.camera->width, s.camera->height);
        else
            std::printf("camera      none (runs frame the bounding box)\n");
        std::string names;
        for (const std::string& n : fx.names()) names += (names.empty() ? "" : ", ") + n;
        std::printf("effects     %s; max depth %d\n", names.c_str(), fx.max_depth);
        for (const std::string& w : s.warnings) std::printf("warning     %s\n", w.c_str());
        exit_status = 0;
    });
}

}  // namespace rtsim
