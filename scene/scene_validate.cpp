#include "scene/scene_validate.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rtsim {

void requireFinite(const glm::vec3& v, const std::string& where, const char* what) {
    if (isFinite(v)) return;
    std::ostringstream msg;
    msg << where << ": non-finite " << what << " (" << v.x << " " << v.y << " " << v.z << ")";
    throw SceneError(msg.str());
}

bool isDegenerate(const Triangle& t) {
    // In double so that large coordinates do not lose the cross product to rounding.
    glm::dvec3 p0(t.p[0]), p1(t.p[1]), p2(t.p[2]);
    glm::dvec3 e0 = p1 - p0, e1 = p2 - p1, e2 = p0 - p2;
    double longest = std::max({glm::dot(e0, e0), glm::dot(e1, e1), glm::dot(e2, e2)});
    double area2 = glm::length(glm::cross(e0, -e2));
    return !(longest > 0.0) || !(area2 > 1e-7 * longest);
}

glm::vec3 faceNormal(const Triangle& t) {
    glm::dvec3 c = glm::cross(glm::dvec3(t.p[1]) - glm::dvec3(t.p[0]),
                              glm::dvec3(t.p[2]) - glm::dvec3(t.p[0]));
    double len = glm::length(c);
    if (!(len > 0.0) || !std::isfinite(len)) return glm::vec3(0.0f);
    return glm::vec3(c / len);
}

namespace {

std::string at(const std::string& label, const char* kind, size_t index) {
    return label + ": " + kind + "[" + std::to_string(index) + "]";
}

void validateCamera(const Camera& c, const std::string& label) {
    requireFinite(c.from, label + ": camera", "eye position");
    requireFinite(c.at, label + ": camera", "target");
    requireFinite(c.up, label + ": camera", "up vector");
    glm::vec3 f = c.at - c.from;
    if (!(glm::length(f) > 0.0f)) throw SceneError(label + ": camera: eye and target coincide");
    if (!(glm::length(glm::cross(f, c.up)) > 0.0f))
        throw SceneError(label + ": camera: up vector is zero or parallel to the view direction");
    if (!(c.fov_y_deg > 0.0f && c.fov_y_deg < 180.0f))
        throw SceneError(label + ": camera: field of view " + std::to_string(c.fov_y_deg) +
                         " deg, expected (0, 180)");
    if (c.width <= 0 || c.height <= 0 || c.width > 65536 || c.height > 65536)
        throw SceneError(label + ": camera: resolution " + std::to_string(c.width) + "x" +
                         std::to_string(c.height) + " out of range [1, 65536]");
}

/// Where a triangle is, named only when an error needs it (a scene of a million triangles
/// builds no million strings): at(label, section, index).
struct TriangleAt {
    const std::string& label;
    const char* section;
    size_t index;
    std::string str() const { return at(label, section, index); }
};

/// The per-triangle checks: finite vertices and a material in range (SceneError naming
/// `where`), normals made unit (the face normal where missing), non-finite UVs zeroed.
/// Returns false for a degenerate triangle, left as it is unless `keep_degenerate` (an
/// instance's copy of a triangle its object keeps: its normals are made unit all the same).
bool validateTriangle(Triangle& t, const TriangleAt& where, uint32_t nmat,
                      bool keep_degenerate = false) {
    for (const glm::vec3& p : t.p)
        if (!isFinite(p)) requireFinite(p, where.str(), "vertex");
    if (t.material >= nmat)
        throw SceneError(where.str() + ": material " + std::to_string(t.material) +
                         " out of range (" + std::to_string(nmat) + " materials)");
    const bool degenerate = isDegenerate(t);
    if (degenerate && !keep_degenerate) return false;
    const glm::vec3 fn = faceNormal(t);
    for (int k = 0; k < 3; ++k) {
        const float len = glm::length(t.n[k]);
        t.n[k] = (std::isfinite(len) && len > 0.0f) ? t.n[k] / len : fn;
        if (!std::isfinite(t.uv[k].x) || !std::isfinite(t.uv[k].y)) t.uv[k] = glm::vec2(0.0f);
    }
    return !degenerate;
}

}  // namespace

void validateScene(Scene& scene, const std::string& label) {
    if (scene.materials.empty()) {
        Material m;
        m.name = "default";
        scene.materials.push_back(m);
    }
    for (size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        std::string where = at(label, "materials", i);
        requireFinite(m.diffuse, where, "diffuse colour");
        requireFinite(m.specular, where, "specular colour");
        requireFinite(m.emission, where, "emission");
        if (!std::isfinite(m.shininess) || !std::isfinite(m.reflectivity) ||
            !std::isfinite(m.transmission) || !std::isfinite(m.ior))
            throw SceneError(where + ": non-finite material parameter");
        if (m.diffuse_texture >= int32_t(scene.textures.size()))
            throw SceneError(where + ": texture " + std::to_string(m.diffuse_texture) +
                             " out of range (" + std::to_string(scene.textures.size()) +
                             " textures)");
    }
    for (size_t i = 0; i < scene.textures.size(); ++i) {
        const Texture& t = scene.textures[i];
        if (t.width <= 0 || t.height <= 0 ||
            t.rgba8.size() != size_t(t.width) * size_t(t.height) * 4)
            throw SceneError(at(label, "textures", i) + ": inconsistent size");
    }
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        Light& l = scene.lights[i];
        std::string where = at(label, "lights", i);
        requireFinite(l.position, where, "position");
        requireFinite(l.direction, where, "direction");
        requireFinite(l.intensity, where, "intensity");
        if (l.type != LightType::Point) {
            float len = glm::length(l.direction);
            if (!(len > 0.0f)) throw SceneError(where + ": zero direction");
            l.direction /= len;
        }
    }
    if (scene.camera) validateCamera(*scene.camera, label);
    if (!std::isfinite(scene.background.x) || !std::isfinite(scene.background.y) ||
        !std::isfinite(scene.background.z))
        throw SceneError(label + ": non-finite background colour");

    const uint32_t nmat = uint32_t(scene.materials.size());
    // The objects first, in their own space: which of their triangles stay.
    std::vector<std::vector<bool>> object_keeps(scene.objects.size());
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        std::vector<Triangle>& tris = scene.objects[o].triangles;
        const std::string where = at(label, "objects", o);
        std::vector<bool>& keep = object_keeps[o];
        keep.resize(tris.size());
        size_t kept = 0;
        for (size_t i = 0; i < tris.size(); ++i) {
            keep[i] = validateTriangle(tris[i], {where, "triangles", i}, nmat);
            if (keep[i]) tris[kept++] = tris[i];
        }
        tris.resize(kept);
    }
    // The flattened triangles: an instance's copy keeps what its object keeps (so that ids
    // are the same in both forms); a triangle of no instance is dropped when degenerate.
    size_t next_instance = 0;
    size_t kept = 0;
    for (size_t i = 0; i < scene.triangles.size();) {
        SceneInstance* inst = nullptr;
        if (next_instance < scene.instances.size()) {
            inst = &scene.instances[next_instance];
            if (inst->object >= scene.objects.size() || inst->first_triangle < i)
                throw SceneError(at(label, "instances", next_instance) +
                                 ": object or first triangle out of order or range");
            if (inst->first_triangle != i) inst = nullptr;
        }
        if (!inst) {
            Triangle& t = scene.triangles[i];
            if (validateTriangle(t, {label, "triangles", i}, nmat)) scene.triangles[kept++] = t;
            else ++scene.stats.degenerate_dropped;
            ++i;
            continue;
        }
        const std::vector<bool>& keep = object_keeps[inst->object];
        if (size_t(i) + keep.size() > scene.triangles.size())
            throw SceneError(at(label, "instances", next_instance) + ": " +
                             std::to_string(keep.size()) + " triangles from " +
                             std::to_string(i) + " exceed the scene's " +
                             std::to_string(scene.triangles.size()));
        inst->first_triangle = uint32_t(kept);
        for (size_t j = 0; j < keep.size(); ++j, ++i) {
            Triangle& t = scene.triangles[i];
            validateTriangle(t, {label, "triangles", i}, nmat, keep[j]);
            if (keep[j]) scene.triangles[kept++] = t;
            else ++scene.stats.degenerate_dropped;
        }
        ++next_instance;
    }
    if (next_instance != scene.instances.size())
        throw SceneError(at(label, "instances", next_instance) +
                         ": first triangle beyond the scene's triangles");
    scene.triangles.resize(kept);
}

}  // namespace rtsim
