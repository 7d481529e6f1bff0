#include "sim/run/scene_json.h"

#include <cmath>

namespace rtsim {

namespace {
nlohmann::json vec(const glm::vec3& v) { return {v.x, v.y, v.z}; }
const char* lightTypeName(LightType t) {
    switch (t) {
        case LightType::Point: return "point";
        case LightType::Spot: return "spot";
        case LightType::Directional: return "directional";
    }
    return "?";
}
}  // namespace

nlohmann::json toJson(const Camera& c) {
    return {{"from", vec(c.from)}, {"at", vec(c.at)},        {"up", vec(c.up)},
            {"fov_y", c.fov_y_deg}, {"width", c.width}, {"height", c.height}};
}

nlohmann::json toJson(const Effects& e) {
    return {{"list", e.names()},         {"primary", e.primary},       {"shadows", e.shadows},
            {"reflection", e.reflection}, {"refraction", e.refraction}, {"textures", e.textures},
            {"emission", e.emission},     {"head_light", e.head_light}, {"max_depth", e.max_depth}};
}

nlohmann::json toJson(const KdBuildStats& s) {
    return {{"triangles", s.triangles},
            {"nodes", s.nodes},
            {"inner_nodes", s.inner_nodes},
            {"leaves", s.leaves},
            {"empty_leaves", s.empty_leaves},
            {"max_depth", s.max_depth},
            {"depth_limit", s.depth_limit},
            {"references", s.references},
            {"avg_triangles_per_leaf", s.avg_triangles_per_leaf},
            {"references_per_triangle", s.references_per_triangle},
            {"sah_cost", s.sah_cost},
            {"build_seconds", s.build_seconds},
            {"cache", s.cache}};
}

nlohmann::json toJson(const LoadStats& s) {
    nlohmann::json j = {{"degenerate_dropped", s.degenerate_dropped},
                        {"primitives_skipped", s.primitives_skipped},
                        {"spheres", s.spheres}, {"cones", s.cones}, {"polygons", s.polygons}};
    if (s.singular_instances > 0) j["singular_instances"] = s.singular_instances;
    return j;
}

nlohmann::json toJson(const RayCounts& r) {
    return {{"primary", r.primary}, {"shadow", r.shadow}, {"reflection", r.reflection},
            {"refraction", r.refraction}, {"total", r.total()}};
}

nlohmann::json toJson(const TraceCounters& t) {
    nlohmann::json j = {{"traversal_steps", t.traversal_steps},
                        {"leaves_visited", t.leaves_visited},
                        {"intersection_tests", t.intersection_tests}};
    if (t.instance_visits > 0 || t.top_level_steps > 0 || t.top_level_leaves > 0) {
        j["top_level_steps"] = t.top_level_steps;
        j["top_level_leaves"] = t.top_level_leaves;
        j["instance_visits"] = t.instance_visits;
    }
    return j;
}

nlohmann::json toJson(const Scene& scene, const InstancedTree& it) {
    size_t stored = 0;
    for (const std::vector<Triangle>* tris : it.object_triangles) stored += tris->size();
    std::vector<size_t> uses(it.objects.size(), 0);
    size_t mirrored = 0, identity = 0;
    for (const SceneInstance& in : it.instances) {
        ++uses[in.object];
        mirrored += in.mirrored;
        identity += in.identity;
    }
    nlohmann::json objects = nlohmann::json::array();
    for (size_t k = 0; k < it.objects.size(); ++k)
        objects.push_back({{"name", scene.objects.empty() ? scene.name : scene.objects[k].name},
                           {"triangles", it.object_triangles[k]->size()},
                           {"instances", uses[k]},
                           {"kdtree_nodes", it.objects[k].nodes.size()}});
    return {{"objects", objects},
            {"instances", it.instances.size()},
            {"identity_instances", identity},
            {"mirrored_instances", mirrored},
            {"stored_triangles", stored},
            {"flattened_triangles", scene.triangles.size()},
            {"top_level", toJson(it.top.stats)},
            {"build_seconds", it.build_seconds},
            {"top_build_seconds", it.top_build_seconds}};
}

nlohmann::json toJson(const MemoryImage& image) {
    nlohmann::json sections = nlohmann::json::array();
    for (const MemorySection& sec : image.sections)
        sections.push_back({{"name", sec.name}, {"base", sec.base}, {"bytes", sec.size},
                            {"record_bytes", sec.record_bytes}});
    return {{"sections", sections}, {"total_bytes", image.bytes.size()},
            {"triangle_records", image.triangle_kind == TriangleRecordKind::UnitTriangle
                                     ? "unit-triangle" : "vertices"}};
}

nlohmann::json sceneSummaryJson(const Scene& scene) {
    nlohmann::json j;
    j["name"] = scene.name;
    j["source"] = scene.source;
    j["triangles"] = scene.triangles.size();
    Aabb b = scene.bounds();
    j["bounds"] = b.empty() ? nlohmann::json(nullptr) : nlohmann::json{{"lo", vec(b.lo)}, {"hi", vec(b.hi)}};
    nlohmann::json mats = nlohmann::json::array();
    std::vector<uint64_t> use(scene.materials.size(), 0);
    for (const Triangle& t : scene.triangles)
        if (t.material < use.size()) ++use[t.material];
    for (size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        mats.push_back({{"name", m.name},
                        {"triangles", use[i]},
                        {"diffuse", vec(m.diffuse)},
                        {"specular", vec(m.specular)},
                        {"shininess", m.shininess},
                        {"emission", vec(m.emission)},
                        {"reflectivity", m.reflectivity},
                        {"transmission", m.transmission},
                        {"ior", m.ior},
                        {"diffuse_texture", m.diffuse_texture}});
    }
    j["materials"] = mats;
    nlohmann::json texs = nlohmann::json::array();
    for (const Texture& t : scene.textures)
        texs.push_back({{"name", t.name}, {"width", t.width}, {"height", t.height}});
    j["textures"] = texs;
    nlohmann::json lights = nlohmann::json::array();
    for (const Light& l : scene.lights)
        lights.push_back({{"type", lightTypeName(l.type)},
                          {"position", vec(l.position)},
                          {"direction", vec(l.direction)},
                          {"intensity", vec(l.intensity)},
                          {"inverse_square", l.inverse_square}});
    j["lights"] = lights;
    j["camera"] = scene.camera ? toJson(*scene.camera) : nlohmann::json(nullptr);
    j["background"] = vec(scene.background);
    j["load_stats"] = toJson(scene.stats);
    j["warnings"] = scene.warnings;
    return j;
}

}  // namespace rtsim
