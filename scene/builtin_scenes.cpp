// The built-in scenes: the Cornell box with a mirror and a glass sphere (the default scene)
// and two procedural scenes whose size parameter scales them to millions of triangles.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

#include "scene/animation.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "scene/tessellate.h"

namespace rtsim {

namespace {

constexpr int kSphereflakeDefault = 3, kSphereflakeMax = 5;
constexpr int kTerrainDefault = 256, kTerrainMax = 4096;
constexpr int kOrbitDefault = 8, kOrbitMax = 1000;

struct BuiltinName {
    std::string base;
    int size = 0;  ///< 0: not given in the name
    bool has_suffix = false;
};

/// Split "terrain:708" into ("terrain", 708); SceneError for a suffix that is not a number.
BuiltinName splitName(const std::string& name) {
    BuiltinName out;
    size_t colon = name.find(':');
    out.base = name.substr(0, colon);
    if (colon == std::string::npos) return out;
    out.has_suffix = true;
    std::string s = name.substr(colon + 1);
    char* end = nullptr;
    long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < 0 || v > 1000000)
        throw SceneError("builtin:" + name + ": size '" + s + "' is not a non-negative integer");
    out.size = int(v);
    return out;
}

Triangle quadTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, uint32_t m) {
    Triangle t;
    t.p[0] = a;
    t.p[1] = b;
    t.p[2] = c;
    for (auto& n : t.n) n = glm::vec3(0.0f);  // flat normals, filled by validation
    for (auto& uv : t.uv) uv = glm::vec2(0.0f);
    t.material = m;
    return t;
}

void addQuad(Scene& s, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
             const glm::vec3& d, uint32_t m) {
    s.triangles.push_back(quadTriangle(a, b, c, m));
    s.triangles.push_back(quadTriangle(a, c, d, m));
}

/// A Blinn-Phong material with an optional mirror weight.
Material plainMaterial(const char* name, glm::vec3 diffuse, glm::vec3 specular = glm::vec3(0.0f),
                       float shininess = 0.0f, float reflectivity = 0.0f) {
    Material m;
    m.name = name;
    m.diffuse = diffuse;
    m.specular = specular;
    m.shininess = shininess;
    m.reflectivity = reflectivity;
    return m;
}

uint32_t addMaterial(Scene& s, Material m) {
    s.materials.push_back(std::move(m));
    return uint32_t(s.materials.size() - 1);
}

void checkTessellation(const std::string& label, int level, int extra) {
    if (level < 0 || level + extra > kMaxTessellationLevel)
        throw SceneError(label + ": tessellation level " + std::to_string(level) +
                         " out of range [0, " + std::to_string(kMaxTessellationLevel - extra) +
                         "]");
}

// ---- cornell ----

/// The Cornell box of the original measurements (the same walls as shared/scenes/obj/
/// cornell_box.obj, front wall open), its two blocks replaced by a mirror sphere (back, left
/// in the image) and a glass sphere (front, right), lit by one point light just under the
/// ceiling. The light's intensity puts irradiance ~0.68 on the floor below it, i.e. radiance
/// ~0.5 from the white floor (albedo 0.73, Lambert without 1/pi as the Whitted shader uses).
Scene cornell(const LoadOptions& options) {
    checkTessellation("builtin:cornell", options.tessellation, 3);
    Scene s;
    Material white, red, green, mirror, glass, lamp;
    white.name = "white";
    white.diffuse = glm::vec3(0.73f);
    red.name = "red";
    red.diffuse = glm::vec3(0.65f, 0.05f, 0.05f);
    green.name = "green";
    green.diffuse = glm::vec3(0.12f, 0.45f, 0.15f);
    mirror.name = "mirror";
    mirror.diffuse = glm::vec3(0.05f);
    mirror.specular = glm::vec3(0.9f);
    mirror.shininess = 1000.0f;
    mirror.reflectivity = 0.9f;
    glass.name = "glass";
    glass.diffuse = glm::vec3(0.0f);
    glass.specular = glm::vec3(0.5f);
    glass.shininess = 1000.0f;
    glass.reflectivity = 0.05f;
    glass.transmission = 0.9f;
    glass.ior = 1.5f;
    lamp.name = "light";
    lamp.diffuse = glm::vec3(0.78f);
    lamp.emission = glm::vec3(1.0f);
    const uint32_t w = addMaterial(s, white), r = addMaterial(s, red), g = addMaterial(s, green),
                   mi = addMaterial(s, mirror), gl = addMaterial(s, glass),
                   la = addMaterial(s, lamp);
    // The walls of cornell_box.obj: floor, ceiling, back, right (green), left (red).
    addQuad(s, {552.8f, 0, 0}, {0, 0, 0}, {0, 0, 559.2f}, {549.6f, 0, 559.2f}, w);
    addQuad(s, {556, 548.8f, 0}, {556, 548.8f, 559.2f}, {0, 548.8f, 559.2f}, {0, 548.8f, 0}, w);
    addQuad(s, {549.6f, 0, 559.2f}, {0, 0, 559.2f}, {0, 548.8f, 559.2f}, {556, 548.8f, 559.2f}, w);
    addQuad(s, {0, 0, 559.2f}, {0, 0, 0}, {0, 548.8f, 0}, {0, 548.8f, 559.2f}, g);
    addQuad(s, {552.8f, 0, 0}, {549.6f, 0, 559.2f}, {556, 548.8f, 559.2f}, {556, 548.8f, 0}, r);
    // The lamp fixture (visible, emissive), just below the ceiling, above the point light.
    addQuad(s, {343, 548.7f, 227}, {343, 548.7f, 332}, {213, 548.7f, 332}, {213, 548.7f, 227}, la);
    appendIcosphere(s.triangles, {370.0f, 100.0f, 350.0f}, 100.0f, options.tessellation + 3, mi);
    appendIcosphere(s.triangles, {185.0f, 80.0f, 170.0f}, 80.0f, options.tessellation + 3, gl);
    Light light;
    light.type = LightType::Point;
    light.position = {278.0f, 540.0f, 279.6f};
    light.intensity = glm::vec3(2.0e5f);
    light.inverse_square = true;
    s.lights.push_back(light);
    Camera cam;
    cam.from = {278.0f, 273.0f, -800.0f};
    cam.at = {278.0f, 273.0f, 0.0f};
    cam.up = {0.0f, 1.0f, 0.0f};
    cam.fov_y_deg = 39.3f;
    cam.width = 512;
    cam.height = 512;
    s.camera = cam;
    return s;
}

// ---- sphereflake ----

/// Eric Haines' sphereflake (SPD "balls"): a sphere with 9 children of a third its radius
/// (6 around its equator, 3 above), recursively; (9^(N+1) - 1) / 8 spheres at level N, on a
/// floor square, three point lights.
Scene sphereflake(int level, const LoadOptions& options) {
    checkTessellation("builtin:sphereflake", options.tessellation, 0);
    Scene s;
    const uint32_t fm = addMaterial(s, plainMaterial("floor", {0.8f, 0.6f, 0.26f}));
    const uint32_t bm =
        addMaterial(s, plainMaterial("ball", {0.5f, 0.45f, 0.35f}, glm::vec3(0.5f), 30.0f, 0.5f));
    addQuad(s, {12, 12, -0.5f}, {-12, 12, -0.5f}, {-12, -12, -0.5f}, {12, -12, -0.5f}, fm);

    struct Item {
        glm::vec3 center, axis;
        float radius;
        int depth;
    };
    // Child directions in the frame (u, v, axis): 6 on the equator, 3 at 60 degrees up.
    std::array<glm::vec3, 9> dirs;
    for (int i = 0; i < 6; ++i) {
        float a = float(M_PI) * float(i) / 3.0f;
        dirs[size_t(i)] = {std::cos(a), std::sin(a), 0.0f};
    }
    for (int i = 0; i < 3; ++i) {
        float a = float(M_PI) * (1.0f / 6.0f + 2.0f * float(i) / 3.0f);
        float e = float(M_PI) / 3.0f;
        dirs[size_t(6 + i)] = {std::cos(a) * std::cos(e), std::sin(a) * std::cos(e), std::sin(e)};
    }
    std::vector<Item> stack{{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.5f, 0}};
    while (!stack.empty()) {
        Item it = stack.back();
        stack.pop_back();
        appendIcosphere(s.triangles, it.center, it.radius, options.tessellation, bm);
        if (it.depth >= level) continue;
        glm::vec3 helper = std::fabs(it.axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        glm::vec3 u = glm::normalize(glm::cross(it.axis, helper));
        glm::vec3 v = glm::cross(it.axis, u);
        float child_r = it.radius / 3.0f;
        for (const glm::vec3& d : dirs) {
            glm::vec3 w = glm::normalize(d.x * u + d.y * v + d.z * it.axis);
            stack.push_back({it.center + w * (it.radius + child_r), w, child_r, it.depth + 1});
        }
    }
    for (const glm::vec3& p : {glm::vec3(4, 3, 2), glm::vec3(1, -4, 4), glm::vec3(-3, 1, 5)}) {
        Light l;
        l.position = p;
        l.intensity = glm::vec3(12.0f);  // ~0.4 irradiance per light at the flake (d ~ 5.5)
        l.inverse_square = true;
        s.lights.push_back(l);
    }
    Camera cam;
    cam.from = {2.1f, 1.3f, 1.7f};
    cam.at = {0.0f, 0.0f, 0.0f};
    cam.up = {0.0f, 0.0f, 1.0f};
    cam.fov_y_deg = 45.0f;
    cam.width = 512;
    cam.height = 512;
    s.camera = cam;
    return s;
}

// ---- terrain ----

/// Deterministic lattice value in [0, 1) (an integer hash; the "seed" is kTerrainSeed).
float latticeValue(int32_t x, int32_t y, uint32_t octave) {
    constexpr uint64_t kTerrainSeed = 0x5eed2026ull;
    uint64_t h = kTerrainSeed ^ (uint64_t(uint32_t(x)) * 0x9E3779B97F4A7C15ull) ^
                 (uint64_t(uint32_t(y)) * 0xC2B2AE3D27D4EB4Full) ^ (uint64_t(octave) << 56);
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return float(h >> 40) / float(1ull << 24);
}

/// Fractal (fBm) value noise: 8 octaves, each twice the frequency and half the amplitude.
float fractalHeight(float x, float y) {
    float sum = 0.0f, amp = 0.5f, freq = 2.0f;
    for (uint32_t o = 0; o < 8; ++o) {
        float fx = x * freq, fy = y * freq;
        float ix = std::floor(fx), iy = std::floor(fy);
        float tx = fx - ix, ty = fy - iy;
        tx = tx * tx * (3.0f - 2.0f * tx);
        ty = ty * ty * (3.0f - 2.0f * ty);
        int32_t xi = int32_t(ix), yi = int32_t(iy);
        float a = latticeValue(xi, yi, o), b = latticeValue(xi + 1, yi, o);
        float c = latticeValue(xi, yi + 1, o), d = latticeValue(xi + 1, yi + 1, o);
        sum += amp * ((a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty);
        amp *= 0.5f;
        freq *= 2.0f;
    }
    return sum;
}

/// A fractal heightfield over [-1, 1]^2 (z up) of n x n quads (2 n^2 triangles), smooth
/// normals, grass below and rock above 60 % of the height range, a sun-like point light.
Scene terrain(int n) {
    Scene s;
    Material grass, rock;
    grass.name = "grass";
    grass.diffuse = glm::vec3(0.25f, 0.45f, 0.15f);
    rock.name = "rock";
    rock.diffuse = glm::vec3(0.5f, 0.45f, 0.4f);
    rock.specular = glm::vec3(0.1f);
    rock.shininess = 20.0f;
    const uint32_t gm = addMaterial(s, grass), rm = addMaterial(s, rock);
    const size_t side = size_t(n) + 1;
    const float height_scale = 0.6f;
    std::vector<float> h(side * side);
    for (size_t j = 0; j < side; ++j)
        for (size_t i = 0; i < side; ++i)
            h[j * side + i] =
                height_scale * fractalHeight(float(i) / float(n), float(j) / float(n));
    const float step = 2.0f / float(n);
    auto pos = [&](size_t i, size_t j) {
        return glm::vec3(-1.0f + step * float(i), -1.0f + step * float(j), h[j * side + i]);
    };
    auto normal = [&](size_t i, size_t j) {
        size_t i0 = i > 0 ? i - 1 : i, i1 = i < size_t(n) ? i + 1 : i;
        size_t j0 = j > 0 ? j - 1 : j, j1 = j < size_t(n) ? j + 1 : j;
        float dx = (h[j * side + i1] - h[j * side + i0]) / (step * float(i1 - i0));
        float dy = (h[j1 * side + i] - h[j0 * side + i]) / (step * float(j1 - j0));
        return glm::normalize(glm::vec3(-dx, -dy, 1.0f));
    };
    const float rock_level = 0.6f * height_scale;
    s.triangles.reserve(size_t(n) * size_t(n) * 2);
    for (size_t j = 0; j < size_t(n); ++j)
        for (size_t i = 0; i < size_t(n); ++i) {
            const size_t ci[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
            const int tri_corners[2][3] = {{0, 1, 2}, {0, 2, 3}};
            for (const auto& tc : tri_corners) {
                Triangle t;
                float mean = 0.0f;
                for (int k = 0; k < 3; ++k) {
                    size_t a = ci[tc[k]][0], b = ci[tc[k]][1];
                    t.p[k] = pos(a, b);
                    t.n[k] = normal(a, b);
                    t.uv[k] = glm::vec2(float(a) / float(n), float(b) / float(n));
                    mean += t.p[k].z / 3.0f;
                }
                t.material = mean > rock_level ? rm : gm;
                s.triangles.push_back(t);
            }
        }
    Light sun;
    sun.position = {-6.0f, -4.0f, 8.0f};
    sun.intensity = glm::vec3(110.0f);  // irradiance ~1 at the terrain (d ~ 10.8)
    sun.inverse_square = true;
    s.lights.push_back(sun);
    Camera cam;
    // A low flyover from one corner: the terrain fills the lower ~80 % of the frame, the sky
    // the rest (as in SaarCOR's "Terrain" benchmark, most primary rays hit geometry).
    cam.from = {-1.05f, -1.05f, 0.75f};
    cam.at = {0.25f, 0.25f, -0.05f};
    cam.up = {0.0f, 0.0f, 1.0f};
    cam.fov_y_deg = 45.0f;
    cam.width = 512;
    cam.height = 512;
    s.camera = cam;
    s.background = glm::vec3(0.35f, 0.55f, 0.85f);
    return s;
}

}  // namespace

std::vector<std::string> builtinSceneNames() {
    return {"cornell", "sphereflake", "terrain", "orbit"};
}

bool isBuiltinScene(const std::string& name) {
    std::string base = name.substr(0, name.find(':'));
    for (const std::string& n : builtinSceneNames())
        if (base == n) return true;
    return false;
}

// ---- orbit ----

/// A dynamic scene of two levels: a planet spinning on a floor and N moons, instances of one
/// shared icosphere object, circling it (on a ring of radius max(6, 0.3 N)) on a pivot node
/// that turns once every 4 s; each moon's
/// own node also spins (a rotation channel of its own) and pulses in size (a step channel). A
/// point light above and a camera looking down at the system.
Scene orbit(int moons, const LoadOptions& options) {
    checkTessellation("builtin:orbit", options.tessellation, 2);
    Scene s;
    const uint32_t fm = addMaterial(s, plainMaterial("floor", {0.6f, 0.6f, 0.65f}));
    const uint32_t pm =
        addMaterial(s, plainMaterial("planet", {0.2f, 0.35f, 0.8f}, glm::vec3(0.3f), 40.0f));
    const uint32_t mm = addMaterial(
        s, plainMaterial("moon", {0.75f, 0.7f, 0.6f}, glm::vec3(0.2f), 200.0f, 0.2f));
    s.objects.resize(3);
    // The ring is wide enough that the moons never touch (1.9 units apart at least).
    const float ring = std::max(6.0f, 0.3f * float(moons));
    const float half = 2.0f * ring;  // the floor's half width
    s.objects[0].name = "floor";
    Scene quad;
    addQuad(quad, {half, -3, -half}, {-half, -3, -half}, {-half, -3, half}, {half, -3, half}, fm);
    s.objects[0].triangles = quad.triangles;
    s.objects[1].name = "planet";
    appendIcosphere(s.objects[1].triangles, glm::vec3(0.0f), 2.0f, options.tessellation + 2, pm);
    s.objects[2].name = "moon";
    appendIcosphere(s.objects[2].triangles, glm::vec3(0.0f), 0.6f, options.tessellation + 1, mm);

    auto node = [&](const std::string& name, int32_t parent, int32_t object) {
        SceneNode n;
        n.name = name;
        n.parent = parent;
        n.object = object;
        s.nodes.push_back(n);
        return uint32_t(s.nodes.size() - 1);
    };
    // A turn about +y in five keys a quarter turn apart (linear keys: slerp between them).
    auto turn = [&](uint32_t target, double seconds, const std::string& name) {
        AnimationChannel c;
        c.name = name;
        c.node = target;
        c.path = AnimationPath::Rotation;
        for (int k = 0; k <= 4; ++k) {
            const double half = 0.25 * M_PI * double(k);  // half of k quarter turns
            c.times.push_back(seconds * 0.25 * double(k));
            c.values.push_back(glm::dvec4(0.0, std::sin(half), 0.0, std::cos(half)));
        }
        s.animations.push_back(c);
    };
    node("floor", -1, 0);
    const uint32_t planet_node = node("planet", -1, 1);
    turn(planet_node, 8.0, "planet spin");
    const uint32_t pivot = node("pivot", -1, -1);
    turn(pivot, 4.0, "orbit");
    for (int i = 0; i < moons; ++i) {
        const double a = 2.0 * M_PI * double(i) / double(moons);
        const uint32_t m = node("moon " + std::to_string(i), int32_t(pivot), 2);
        s.nodes[m].has_translation = true;
        s.nodes[m].translation = glm::dvec3(ring * std::cos(a), 0.5 * std::sin(3.0 * a),
                                            ring * std::sin(a));
        turn(m, 1.0 + 0.25 * double(i % 4), "moon " + std::to_string(i) + " spin");
        AnimationChannel pulse;
        pulse.name = "moon " + std::to_string(i) + " pulse";
        pulse.node = m;
        pulse.path = AnimationPath::Scale;
        pulse.interpolation = Interpolation::Step;
        pulse.times = {0.0, 1.0, 2.0, 3.0};
        const double big = 1.0 + 0.3 * double(i % 3);
        pulse.values = {glm::dvec4(1.0), glm::dvec4(big, big, big, 0.0), glm::dvec4(1.0),
                        glm::dvec4(big, big, big, 0.0)};
        s.animations.push_back(pulse);
    }
    Light light;
    light.type = LightType::Point;
    const float scale = ring / 6.0f;
    light.position = glm::vec3(0.0f, 12.0f, 4.0f) * scale;
    light.intensity = glm::vec3(150.0f * scale * scale);
    s.lights.push_back(light);
    Camera cam;
    cam.from = glm::vec3(0.0f, 9.0f, 16.0f) * scale;
    cam.at = {0.0f, -1.0f, 0.0f};
    cam.up = {0.0f, 1.0f, 0.0f};
    cam.fov_y_deg = 45.0f;
    cam.width = 512;
    cam.height = 384;
    s.camera = cam;
    return poseScene(s, 0.0);  // places every object by its node
}

Scene loadBuiltin(const std::string& name, const LoadOptions& options) {
    BuiltinName bn = splitName(name);
    const int size = bn.has_suffix ? bn.size : options.builtin_size;
    const std::string label = "builtin:" + name;
    Scene s;
    if (bn.base == "cornell") {
        if (bn.has_suffix) throw SceneError(label + ": cornell takes no size parameter");
        s = cornell(options);
    } else if (bn.base == "sphereflake") {
        int level = size > 0 || bn.has_suffix ? size : kSphereflakeDefault;
        if (level < 0 || level > kSphereflakeMax)
            throw SceneError(label + ": sphereflake level " + std::to_string(level) +
                             " out of range [0, " + std::to_string(kSphereflakeMax) + "]");
        s = sphereflake(level, options);
        uint64_t spheres = 0, per_level = 1;
        for (int l = 0; l <= level; ++l, per_level *= 9) spheres += per_level;
        s.stats.spheres = spheres;
    } else if (bn.base == "terrain") {
        int n = size > 0 ? size : kTerrainDefault;
        if (bn.has_suffix && bn.size == 0)
            throw SceneError(label + ": terrain size must be at least 1");
        if (n > kTerrainMax)
            throw SceneError(label + ": terrain size " + std::to_string(n) + " out of range [1, " +
                             std::to_string(kTerrainMax) + "]");
        s = terrain(n);
    } else if (bn.base == "orbit") {
        const int n = size > 0 || bn.has_suffix ? size : kOrbitDefault;
        if (n < 1 || n > kOrbitMax)
            throw SceneError(label + ": orbit moons " + std::to_string(n) + " out of range [1, " +
                             std::to_string(kOrbitMax) + "]");
        s = orbit(n, options);
    } else {
        std::string names;
        for (const std::string& n : builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
        throw SceneError(label + ": unknown built-in scene (built-ins: " + names + ")");
    }
    s.name = name;
    s.source = "builtin:" + name;
    validateScene(s, label);
    return s;
}

}  // namespace rtsim
