// Wavefront OBJ + MTL into a Scene (our own line-by-line parser).
//
// OBJ: v, vt, vn, f (polygons of any size, triangulated by ear clipping; indices 1-based or
// negative = relative to the end; forms v, v/vt, v/vt/vn, v//vn), o and g (names only),
// mtllib and usemtl; other statements (s, l, p, curves) are ignored. UVs are converted to the
// glTF convention of the Texture rows (origin at the top-left): uv = (u, 1 - v).
// MTL onto the Whitted material: Kd -> diffuse, Ks -> specular, Ns -> shininess, Ni -> ior,
// d -> transmission = 1 - d, Tr -> transmission = Tr (Tr is 1 - d), illum 3..7 (ray-traced
// reflection on) -> reflectivity = max component of Ks, Ke -> emission, and Ka with any
// component above 1 -> emission = Ka (the convention of the Cornell box files, whose light
// has Ka 20 20 20), map_Kd -> diffuse texture (read with OpenImageIO into RGBA8).
// Every material of every mtllib is kept, in order of definition, so that one referenced by
// no face (the Cornell box light) is still in Scene::materials.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "scene/source_path.h"
#include "scene/triangulate.h"

namespace rtsim {

namespace {

std::string printable(const std::string& s) {
    std::string out;
    for (char c : s.substr(0, 32)) out += (c >= 32 && c < 127) ? c : '?';
    return out;
}

/// One line split into whitespace-separated words, with its location for messages.
struct Line {
    std::vector<std::string> words;
    std::string where;  ///< "file.obj:12"

    SceneError error(const std::string& what) const { return SceneError(where + ": " + what); }

    float number(size_t i, const char* what) const {
        if (i >= words.size()) throw error(std::string("missing ") + what);
        const std::string& w = words[i];
        char* end = nullptr;
        double v = std::strtod(w.c_str(), &end);
        if (end == w.c_str() || *end != '\0')
            throw error(std::string("expected ") + what + ", got '" + printable(w) + "'");
        if (!std::isfinite(v) || std::fabs(v) > 3.0e38)
            throw error(std::string("non-finite ") + what + " '" + printable(w) + "'");
        return float(v);
    }
    glm::vec3 vec3(size_t i, const char* what) const {
        return {number(i, what), number(i + 1, what), number(i + 2, what)};
    }
};

/// Read a text file line by line, splitting each line into words (any byte <= ' ' separates
/// words, so binary garbage never produces a surprising token); '#' starts a comment.
template <typename Fn>
void forEachLine(const std::string& path, const std::string& label, Fn&& fn) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path + ": cannot open file");
    std::string text;
    int number = 0;
    Line line;
    while (std::getline(in, text)) {
        ++number;
        // Continuation lines ("\" at the end) join the next line.
        while (!text.empty() && text.back() == '\\' && in) {
            text.pop_back();
            std::string more;
            if (!std::getline(in, more)) break;
            ++number;
            text += ' ' + more;
        }
        line.words.clear();
        size_t i = 0;
        while (i < text.size()) {
            while (i < text.size() && static_cast<unsigned char>(text[i]) <= ' ') ++i;
            if (i >= text.size() || text[i] == '#') break;
            size_t start = i;
            while (i < text.size() && static_cast<unsigned char>(text[i]) > ' ' && text[i] != '#')
                ++i;
            line.words.push_back(text.substr(start, i - start));
        }
        if (line.words.empty()) continue;
        line.where = label + ":" + std::to_string(number);
        fn(line);
    }
}

/// Read an image file with OpenImageIO into an RGBA8 texture (grey and grey+alpha expanded,
/// a missing alpha set to 255).
Texture readTextureImage(const std::string& path, const std::string& where) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw SceneError(where + ": cannot read texture '" + path + "': " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    const int w = spec.width, h = spec.height, c = spec.nchannels;
    if (w <= 0 || h <= 0 || c <= 0 || int64_t(w) * h > (int64_t(1) << 28))
        throw SceneError(where + ": texture '" + path + "' has an unsupported size");
    std::vector<uint8_t> raw(size_t(w) * size_t(h) * size_t(c));
    if (!in->read_image(0, 0, 0, c, OIIO::TypeDesc::UINT8, raw.data()))
        throw SceneError(where + ": cannot decode texture '" + path + "': " + in->geterror());
    in->close();
    Texture t;
    t.name = path;
    t.width = w;
    t.height = h;
    t.rgba8.resize(size_t(w) * size_t(h) * 4);
    for (size_t i = 0; i < size_t(w) * size_t(h); ++i) {
        const uint8_t* s = &raw[i * size_t(c)];
        uint8_t* d = &t.rgba8[i * 4];
        if (c >= 3) {
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
            d[3] = c >= 4 ? s[3] : 255;
        } else {
            d[0] = d[1] = d[2] = s[0];
            d[3] = c == 2 ? s[1] : 255;
        }
    }
    return t;
}

class ObjReader {
  public:
    ObjReader(const std::string& path, const LoadOptions& options)
        : path_(path), label_(sourceLabel(path)), dir_(sourceDirectory(path)) {
        (void)options;
        scene_.source = path;
        scene_.name = label_.substr(0, label_.find_last_of('.'));
    }

    Scene read() {
        forEachLine(path_, label_, [this](const Line& l) { objLine(l); });
        validateScene(scene_, label_);
        return std::move(scene_);
    }

  private:
    void objLine(const Line& l) {
        const std::string& kw = l.words[0];
        if (kw == "v") {
            positions_.push_back(l.vec3(1, "vertex coordinate"));
        } else if (kw == "vt") {
            float u = l.number(1, "texture coordinate");
            float v = l.words.size() > 2 ? l.number(2, "texture coordinate") : 0.0f;
            uvs_.push_back(glm::vec2(u, 1.0f - v));
        } else if (kw == "vn") {
            normals_.push_back(l.vec3(1, "normal component"));
        } else if (kw == "f") {
            face(l);
        } else if (kw == "mtllib") {
            for (size_t i = 1; i < l.words.size(); ++i) mtllib(l, l.words[i]);
        } else if (kw == "usemtl") {
            if (l.words.size() < 2) throw l.error("usemtl needs a material name");
            auto it = material_ids_.find(l.words[1]);
            if (it == material_ids_.end()) {
                scene_.warnings.push_back(l.where + ": material '" + printable(l.words[1]) +
                                          "' is not defined; using a default material");
                Material m;
                m.name = l.words[1];
                scene_.materials.push_back(m);
                it = material_ids_.emplace(l.words[1], uint32_t(scene_.materials.size() - 1)).first;
            }
            current_material_ = int64_t(it->second);
        } else if (kw == "o" || kw == "g" || kw == "s" || kw == "l" || kw == "p" || kw == "vp" ||
                   kw == "cstype" || kw == "deg" || kw == "curv" || kw == "curv2" || kw == "surf" ||
                   kw == "parm" || kw == "trim" || kw == "hole" || kw == "end" || kw == "mg" ||
                   kw == "usemap" || kw == "maplib" || kw == "lod" || kw == "bevel" ||
                   kw == "c_interp" || kw == "d_interp" || kw == "shadow_obj" ||
                   kw == "trace_obj") {
            // Grouping, smoothing groups and free-form geometry: not rendered.
        } else {
            throw l.error("unknown statement '" + printable(kw) + "'");
        }
    }

    /// Resolve one 1-based or negative OBJ index against `count` elements.
    static uint32_t resolve(const Line& l, const std::string& text, size_t count, const char* kind,
                            const char* plural) {
        char* end = nullptr;
        errno = 0;
        long long v = std::strtoll(text.c_str(), &end, 10);
        if (end == text.c_str() || *end != '\0' || errno == ERANGE)
            throw l.error(std::string("bad ") + kind + " index '" + printable(text) + "'");
        long long idx = v > 0 ? v - 1 : (long long)count + v;
        if (v == 0 || idx < 0 || idx >= (long long)count)
            throw l.error(std::string(kind) + " index " + std::to_string(v) + " out of range (" +
                          std::to_string(count) + " " + plural + ")");
        return uint32_t(idx);
    }

    void face(const Line& l) {
        if (l.words.size() < 4) throw l.error("a face needs at least 3 vertices");
        struct Corner {
            uint32_t p;
            int64_t t = -1, n = -1;
        };
        std::vector<Corner> corners;
        for (size_t i = 1; i < l.words.size(); ++i) {
            const std::string& w = l.words[i];
            size_t s1 = w.find('/');
            Corner c;
            c.p = resolve(l, w.substr(0, s1), positions_.size(), "vertex", "vertices");
            if (s1 != std::string::npos) {
                size_t s2 = w.find('/', s1 + 1);
                std::string t =
                    w.substr(s1 + 1, s2 == std::string::npos ? std::string::npos : s2 - s1 - 1);
                if (!t.empty())
                    c.t = resolve(l, t, uvs_.size(), "texture coordinate", "texture coordinates");
                if (s2 != std::string::npos) {
                    std::string n = w.substr(s2 + 1);
                    if (n.empty() || n.find('/') != std::string::npos)
                        throw l.error("bad face vertex '" + printable(w) + "'");
                    c.n = resolve(l, n, normals_.size(), "normal", "normals");
                }
            }
            corners.push_back(c);
        }
        if (current_material_ < 0) {
            Material m;
            m.name = "obj_default";
            scene_.materials.push_back(m);
            current_material_ = int64_t(scene_.materials.size() - 1);
        }
        std::vector<glm::vec3> pts;
        for (const Corner& c : corners) pts.push_back(positions_[c.p]);
        std::vector<std::array<uint32_t, 3>> tris;
        if (pts.size() == 3)
            tris.push_back({0, 1, 2});
        else
            tris = triangulatePolygon(pts);
        if (pts.size() > 3) ++scene_.stats.polygons;
        for (const auto& t : tris) {
            Triangle tri;
            for (int k = 0; k < 3; ++k) {
                const Corner& c = corners[t[size_t(k)]];
                tri.p[k] = positions_[c.p];
                tri.n[k] = c.n >= 0 ? normals_[size_t(c.n)] : glm::vec3(0.0f);  // 0: filled later
                tri.uv[k] = c.t >= 0 ? uvs_[size_t(c.t)] : glm::vec2(0.0f);
            }
            tri.material = uint32_t(current_material_);
            scene_.triangles.push_back(tri);
        }
    }

    void mtllib(const Line& at, const std::string& name) {
        const std::string path = dir_ + name;
        std::ifstream probe(path);
        if (!probe) {
            scene_.warnings.push_back(at.where + ": material library '" + printable(name) +
                                      "' not found; its materials are defaults");
            return;
        }
        probe.close();
        Material* m = nullptr;
        forEachLine(path, sourceLabel(path), [&](const Line& l) {
            const std::string& kw = l.words[0];
            if (kw == "newmtl") {
                if (l.words.size() < 2) throw l.error("newmtl needs a name");
                Material nm;
                nm.name = l.words[1];
                nm.diffuse = glm::vec3(0.8f);
                auto it = material_ids_.find(nm.name);
                if (it != material_ids_.end()) {
                    scene_.materials[it->second] = nm;  // redefinition replaces
                    m = &scene_.materials[it->second];
                } else {
                    scene_.materials.push_back(nm);
                    material_ids_.emplace(nm.name, uint32_t(scene_.materials.size() - 1));
                    m = &scene_.materials.back();
                }
                return;
            }
            if (!m) throw l.error("'" + printable(kw) + "' before any newmtl");
            if (kw == "Kd") {
                m->diffuse = l.vec3(1, "Kd component");
            } else if (kw == "Ks") {
                m->specular = l.vec3(1, "Ks component");
                applyIllum(*m);
            } else if (kw == "Ke") {
                m->emission = l.vec3(1, "Ke component");
            } else if (kw == "Ka") {
                glm::vec3 ka = l.vec3(1, "Ka component");
                if (ka.x > 1.0f || ka.y > 1.0f || ka.z > 1.0f) m->emission = ka;
            } else if (kw == "Ns") {
                m->shininess = std::max(0.0f, l.number(1, "Ns"));
            } else if (kw == "Ni") {
                m->ior = l.number(1, "Ni");
                if (!(m->ior > 0.0f)) throw l.error("Ni must be positive");
            } else if (kw == "d") {
                size_t i = (l.words.size() > 2 && l.words[1] == "-halo") ? 2 : 1;
                m->transmission = std::clamp(1.0f - l.number(i, "d"), 0.0f, 1.0f);
            } else if (kw == "Tr") {
                m->transmission = std::clamp(l.number(1, "Tr"), 0.0f, 1.0f);
            } else if (kw == "illum") {
                float v = l.number(1, "illum model");
                illum_[m->name] = int(v);
                applyIllum(*m);
            } else if (kw == "map_Kd") {
                if (l.words.size() < 2) throw l.error("map_Kd needs a file name");
                m->diffuse_texture = texture(l, dir_ + l.words.back());
            } else {
                // Other MTL statements (Tf, sharpness, bump and other maps) do not affect
                // the Whitted material.
            }
        });
    }

    void applyIllum(Material& m) {
        auto it = illum_.find(m.name);
        int illum = it == illum_.end() ? -1 : it->second;
        m.reflectivity =
            (illum >= 3 && illum <= 7)
                ? std::clamp(std::max({m.specular.x, m.specular.y, m.specular.z}), 0.0f, 1.0f)
                : 0.0f;
    }

    int32_t texture(const Line& l, const std::string& path) {
        auto it = texture_ids_.find(path);
        if (it != texture_ids_.end()) return it->second;
        scene_.textures.push_back(readTextureImage(path, l.where));
        int32_t id = int32_t(scene_.textures.size() - 1);
        texture_ids_.emplace(path, id);
        return id;
    }

    std::string path_, label_, dir_;
    Scene scene_;
    std::vector<glm::vec3> positions_, normals_;
    std::vector<glm::vec2> uvs_;
    std::map<std::string, uint32_t> material_ids_;
    std::map<std::string, int> illum_;
    std::map<std::string, int32_t> texture_ids_;
    int64_t current_material_ = -1;
};

}  // namespace

Scene loadObj(const std::string& path, const LoadOptions& options) {
    return ObjReader(path, options).read();
}

}  // namespace rtsim
