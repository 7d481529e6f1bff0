// NFF (Neutral File Format, Eric Haines' Standard Procedural Database; the specification is
// shared/scenes/nff/NFF.TXT) into a Scene.
//
// Mapping decisions (NFF.TXT leaves shading to the renderer):
// - "f r g b Kd Ks Shine T ior": diffuse = colour * Kd; specular = Ks (white highlights, as
//   the SPD renderers draw them); shininess = Shine; reflectivity = Ks (the SPD renderers use
//   Ks as the weight of the reflected ray); transmission = T; ior as given (1 where it is not
//   positive, e.g. the "0" that opaque materials of gears.nff carry).
// - "l x y z [r g b]": point lights without distance falloff (inverse_square = false).
//   NFF.TXT gives lights "a non-zero intensity of no particular value ... the program can
//   determine a useful intensity", so a light without colour gets the SPD convention of white
//   scaled by 1 / sqrt(number of lights), which keeps the total exposure near 1 whatever the
//   count; a given colour is used as the intensity as is.
// - "v": angle is measured between the centres of the top and bottom pixel rows, hence
//   tan(fov_y / 2) = tan(angle / 2) * yres / (yres - 1); resolution defaults to 512 x 512.
// - "s", "c": tessellated at LoadOptions::tessellation (scene/tessellate.h); cones are open.
// - "p", "pp": triangulated by ear clipping (scene/triangulate.h); "p" gets the polygon's
//   face normal, "pp" its per-vertex normals.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "scene/source_path.h"
#include "scene/tessellate.h"
#include "scene/triangulate.h"

namespace rtsim {

namespace {

/// Whitespace-separated tokens with their line numbers; '#' starts a comment to the end of
/// the line. Any byte <= ' ' separates tokens, so binary garbage cannot confuse the reader.
class NffTokens {
  public:
    NffTokens(std::string text, std::string label)
        : text_(std::move(text)), label_(std::move(label)) {}

    /// Advance to the next token; false at the end of the file.
    bool peek() {
        while (pos_ < text_.size()) {
            unsigned char c = static_cast<unsigned char>(text_[pos_]);
            if (c == '\n') {
                ++line_;
                ++pos_;
            } else if (c <= ' ') {
                ++pos_;
            } else if (c == '#') {
                while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
            } else {
                return true;
            }
        }
        return false;
    }
    /// Line of the next token (after peek()).
    int line() const { return line_; }
    /// The next token without consuming it ("" at the end of the file).
    std::string peekToken() {
        if (!peek()) return "";
        size_t end = pos_;
        while (end < text_.size() && static_cast<unsigned char>(text_[end]) > ' ' &&
               text_[end] != '#')
            ++end;
        return text_.substr(pos_, end - pos_);
    }
    /// Consume the next token; SceneError naming `expected` at the end of the file.
    std::string next(const char* expected) {
        if (!peek()) throw error(std::string("unexpected end of file, expected ") + expected);
        size_t start = pos_;
        while (pos_ < text_.size() && static_cast<unsigned char>(text_[pos_]) > ' ' &&
               text_[pos_] != '#')
            ++pos_;
        return text_.substr(start, pos_ - start);
    }
    /// Whether a further token follows on line `line` (optional trailing values).
    bool nextOnLine(int line) { return peek() && line_ == line; }

    float number(const char* expected) {
        std::string tok = next(expected);
        errno = 0;
        char* end = nullptr;
        double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0')
            throw error(std::string("expected ") + expected + ", got '" + printable(tok) + "'");
        if (!std::isfinite(v) || std::fabs(v) > 3.0e38)
            throw error(std::string("non-finite ") + expected + " '" + printable(tok) + "'");
        return float(v);
    }
    long integer(const char* expected, long lo, long hi) {
        std::string tok = next(expected);
        char* end = nullptr;
        errno = 0;
        long v = std::strtol(tok.c_str(), &end, 10);
        if (end == tok.c_str() || *end != '\0' || errno == ERANGE)
            throw error(std::string("expected ") + expected + ", got '" + printable(tok) + "'");
        if (v < lo || v > hi)
            throw error(std::string(expected) + " " + std::to_string(v) + " out of range [" +
                        std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return v;
    }
    glm::vec3 vec3(const char* expected) {
        glm::vec3 v;
        v.x = number(expected);
        v.y = number(expected);
        v.z = number(expected);
        return v;
    }
    SceneError error(const std::string& what) const { return errorAt(line_, what); }
    SceneError errorAt(int line, const std::string& what) const {
        return SceneError(label_ + ":" + std::to_string(line) + ": " + what);
    }
    static std::string printable(const std::string& s) {
        std::string out;
        for (char c : s.substr(0, 32)) out += (c >= 32 && c < 127) ? c : '?';
        return out;
    }

  private:
    std::string text_;
    std::string label_;
    size_t pos_ = 0;
    int line_ = 1;
};

constexpr long kMaxPolygonVertices = 1 << 20;

}  // namespace

Scene loadNff(const std::string& path, const LoadOptions& options) {
    const std::string label = sourceLabel(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path + ": cannot open file");
    std::ostringstream buf;
    buf << in.rdbuf();
    NffTokens tok(buf.str(), label);
    if (options.tessellation < 0 || options.tessellation > kMaxTessellationLevel)
        throw SceneError(label + ": tessellation level " + std::to_string(options.tessellation) +
                         " out of range [0, " + std::to_string(kMaxTessellationLevel) + "]");
    const int level = options.tessellation;

    Scene scene;
    scene.source = path;
    scene.name = label.substr(0, label.find_last_of('.'));
    std::vector<size_t> uncoloured_lights;
    std::map<std::tuple<float, float, float, float, float, float, float, float>, uint32_t>
        material_ids;
    int64_t current_material = -1;
    auto material = [&]() -> uint32_t {
        if (current_material < 0) {
            Material m;
            m.name = "nff_default";
            scene.materials.push_back(m);
            current_material = int64_t(scene.materials.size() - 1);
        }
        return uint32_t(current_material);
    };

    while (tok.peek()) {
        const int line = tok.line();
        const std::string kw = tok.next("an entity");
        if (kw == "v") {
            Camera cam;
            bool have_from = false, have_at = false, have_up = false, have_angle = false;
            float angle = 45.0f;
            int xres = 512, yres = 512;
            while (tok.peek()) {
                std::string key = tok.next("a view parameter");
                if (key == "from") {
                    cam.from = tok.vec3("'from' coordinate");
                    have_from = true;
                } else if (key == "at") {
                    cam.at = tok.vec3("'at' coordinate");
                    have_at = true;
                } else if (key == "up") {
                    cam.up = tok.vec3("'up' coordinate");
                    have_up = true;
                } else if (key == "angle") {
                    angle = tok.number("view angle");
                    if (!(angle > 0.0f && angle < 180.0f))
                        throw tok.error("view angle " + std::to_string(angle) +
                                        " out of range (0, 180) degrees");
                    have_angle = true;
                } else if (key == "hither") {
                    tok.number("hither distance");
                } else if (key == "resolution") {
                    xres = int(tok.integer("x resolution", 1, 65536));
                    yres = int(tok.integer("y resolution", 1, 65536));
                } else {
                    throw tok.error("unknown view parameter '" + NffTokens::printable(key) +
                                    "' (expected from, at, up, angle, hither, resolution)");
                }
                // Stop at the first token that is not a view parameter.
                std::string k = tok.peekToken();
                if (k != "from" && k != "at" && k != "up" && k != "angle" && k != "hither" &&
                    k != "resolution")
                    break;
            }
            if (!have_from || !have_at || !have_up || !have_angle)
                throw tok.errorAt(line, "view needs from, at, up and angle");
            cam.width = xres;
            cam.height = yres;
            double half = std::tan(double(angle) * M_PI / 360.0);
            if (yres > 1) half *= double(yres) / double(yres - 1);
            cam.fov_y_deg = float(2.0 * std::atan(half) * 180.0 / M_PI);
            scene.camera = cam;
        } else if (kw == "b") {
            scene.background = tok.vec3("background colour");
        } else if (kw == "l") {
            Light l;
            l.type = LightType::Point;
            l.inverse_square = false;
            l.position = tok.vec3("light position");
            if (tok.nextOnLine(line)) {
                l.intensity = tok.vec3("light colour");
            } else {
                uncoloured_lights.push_back(scene.lights.size());
            }
            scene.lights.push_back(l);
        } else if (kw == "f") {
            float v[8];
            static const char* names[8] = {"red", "green", "blue", "Kd",
                                           "Ks",  "Shine", "T",    "index of refraction"};
            for (int i = 0; i < 8; ++i) v[i] = tok.number(names[i]);
            auto key = std::make_tuple(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
            auto it = material_ids.find(key);
            if (it != material_ids.end()) {
                current_material = it->second;
            } else {
                Material m;
                m.name = "nff_" + std::to_string(scene.materials.size()) + "_line" +
                         std::to_string(line);
                glm::vec3 colour(v[0], v[1], v[2]);
                m.diffuse = colour * v[3];
                m.specular = glm::vec3(v[4]);
                m.shininess = v[5];
                m.reflectivity = std::fmin(std::fmax(v[4], 0.0f), 1.0f);
                m.transmission = std::fmin(std::fmax(v[6], 0.0f), 1.0f);
                m.ior = v[7] > 0.0f ? v[7] : 1.0f;
                scene.materials.push_back(m);
                current_material = int64_t(scene.materials.size() - 1);
                material_ids.emplace(key, uint32_t(current_material));
            }
        } else if (kw == "s") {
            glm::vec3 c = tok.vec3("sphere centre");
            float r = tok.number("sphere radius");
            appendIcosphere(scene.triangles, c, r, level, material());
            ++scene.stats.spheres;
        } else if (kw == "c") {
            glm::vec3 base = tok.vec3("cone base");
            float rb = tok.number("cone base radius");
            glm::vec3 apex = tok.vec3("cone apex");
            float ra = tok.number("cone apex radius");
            if (base == apex) throw tok.errorAt(line, "cone base and apex coincide");
            appendCone(scene.triangles, base, rb, apex, ra, level, material());
            ++scene.stats.cones;
        } else if (kw == "p" || kw == "pp") {
            const bool patch = kw == "pp";
            long count = tok.integer("vertex count", 3, kMaxPolygonVertices);
            std::vector<glm::vec3> pts, normals;
            for (long i = 0; i < count; ++i) {
                pts.push_back(tok.vec3("polygon vertex"));
                if (patch) normals.push_back(tok.vec3("patch normal"));
            }
            uint32_t mat = material();
            glm::dvec3 nn = newellNormal(pts);
            double len = glm::length(nn);
            glm::vec3 flat = len > 0.0 ? glm::vec3(nn / len) : glm::vec3(0.0f);
            for (const auto& t : triangulatePolygon(pts)) {
                Triangle tri;
                for (int k = 0; k < 3; ++k) {
                    tri.p[k] = pts[t[size_t(k)]];
                    tri.n[k] = patch ? normals[t[size_t(k)]] : flat;
                    tri.uv[k] = glm::vec2(0.0f);
                }
                tri.material = mat;
                scene.triangles.push_back(tri);
            }
            ++scene.stats.polygons;
        } else {
            throw tok.errorAt(line, "unknown entity '" + NffTokens::printable(kw) +
                                        "' (expected v, b, l, f, c, s, p, pp or #)");
        }
    }
    if (!uncoloured_lights.empty()) {
        float scale = 1.0f / std::sqrt(float(scene.lights.size()));
        for (size_t i : uncoloured_lights) scene.lights[i].intensity = glm::vec3(scale);
    }
    validateScene(scene, label);
    return scene;
}

}  // namespace rtsim
