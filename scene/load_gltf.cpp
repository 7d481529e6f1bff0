// glTF 2.0 (.gltf with embedded or external buffers, .glb) into a Scene, through tinygltf
// (which parses the JSON, resolves buffers and decodes images); geometry, transforms and
// every index are checked here, so that a malformed file gives a SceneError naming the file
// and JSON path instead of an out-of-bounds read.
//
// Material mapping (pbrMetallicRoughness onto the Whitted material of scene/scene.h):
//   diffuse      = baseColorFactor.rgb (baseColorTexture as the diffuse texture)
//   reflectivity = metallic * (1 - roughness)                (mirror weight)
//   specular     = mix(0.04, baseColor, metallic) * (1 - roughness)
//   shininess    = 2 / alpha^2 - 2 with alpha = roughness^2, clamped to [1, 10000]
//                  (the Blinn-Phong exponent whose lobe matches GGX of that roughness)
//   emission     = emissiveFactor * KHR_materials_emissive_strength.emissiveStrength
//   transmission = KHR_materials_transmission.transmissionFactor, ior = KHR_materials_ior.ior
//   metallic, roughness are kept as given, for reports.
// Lights: KHR_lights_punctual point / spot / directional, placed by their node's transform
// (position = M * origin, direction = M * -Z); intensity = colour * intensity, with the glTF
// inverse-square falloff for point and spot lights; spot cone angles become cosines.
// Camera: the first perspective camera in the scene's depth-first node order (or
// LoadOptions::camera_index), looking down its local -Z with +Y up; yfov (radians) becomes
// fov_y_deg; height 512, width 512 * aspectRatio when given (else 512).
// Geometry: TRIANGLES primitives (other modes are skipped with a warning and counted);
// POSITION, NORMAL (absent: flat face normals), TEXCOORD_0 (float or normalized
// unsigned byte / short); normals by the inverse transpose of the node matrix; winding
// flipped where the matrix mirrors (negative determinant). Sparse accessors are applied.
// Two-level form: each mesh a node references is one SceneObject (its triangles in mesh space,
// stored once) and each such node a SceneInstance (world matrix and its inverse, in float);
// the flattened triangles are the instances' copies, in node order. A node whose matrix is
// singular (or whose inverse overflows float) is flattened only, with a warning.
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "scene/animation.h"
#include "scene/instances.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "scene/source_path.h"

namespace rtsim {

namespace {

std::string idx(const char* array, size_t i) {
    return std::string(array) + "[" + std::to_string(i) + "]";
}

/// Largest accessor without a bufferView (its elements are zeros plus sparse values, so
/// the file's size does not bound them).
constexpr size_t kMaxImplicitElements = size_t(1) << 24;

class GltfReader {
  public:
    GltfReader(const std::string& path, const LoadOptions& options)
        : path_(path), label_(sourceLabel(path)), options_(options) {
        scene_.source = path;
        scene_.name = label_.substr(0, label_.find_last_of('.'));
    }

    Scene read() {
        parse();
        for (size_t i = 0; i < model_.textures.size(); ++i) texture_ids_.push_back(-1);
        for (size_t i = 0; i < model_.materials.size(); ++i) convertMaterial(i);
        traverse();
        readAnimations();
        if (options_.camera_index >= 0) {
            if (size_t(options_.camera_index) >= cameras_.size())
                throw SceneError(label_ + ": camera index " +
                                 std::to_string(options_.camera_index) + " out of range (" +
                                 std::to_string(cameras_.size()) + " perspective cameras)");
            scene_.camera = cameras_[size_t(options_.camera_index)];
        } else if (!cameras_.empty()) {
            scene_.camera = cameras_.front();
        }
        validateScene(scene_, label_);
        return std::move(scene_);
    }

  private:
    SceneError error(const std::string& json_path, const std::string& what) const {
        return SceneError(label_ + ": " + json_path + ": " + what);
    }

    void parse() {
        std::ifstream in(path_, std::ios::binary);
        if (!in) throw SceneError(path_ + ": cannot open file");
        std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
        if (bytes.size() >= (size_t(1) << 31)) throw SceneError(label_ + ": file too large");
        tinygltf::TinyGLTF loader;
        std::string err, warn;
        bool ok;
        const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
        if (binary) {
            checkGlbHeader(bytes);
            ok = loader.LoadBinaryFromMemory(&model_, &err, &warn, bytes.data(),
                                             unsigned(bytes.size()), sourceDirectory(path_));
        } else {
            ok = loader.LoadASCIIFromString(&model_, &err, &warn,
                                            reinterpret_cast<const char*>(bytes.data()),
                                            unsigned(bytes.size()), sourceDirectory(path_));
        }
        if (!warn.empty()) scene_.warnings.push_back(label_ + ": " + warn);
        if (!ok) {
            while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
            throw SceneError(label_ + ": " + (err.empty() ? "not a valid glTF file" : err));
        }
    }

    /// GLB container sanity (12-byte header, then a JSON chunk) before tinygltf reads it.
    void checkGlbHeader(const std::vector<unsigned char>& b) const {
        auto u32 = [&](size_t off) {
            uint32_t v;
            std::memcpy(&v, b.data() + off, 4);
            return v;
        };
        if (b.size() < 20) throw SceneError(label_ + ": truncated GLB header");
        if (u32(4) != 2)
            throw SceneError(label_ + ": GLB version " + std::to_string(u32(4)) + ", expected 2");
        if (u32(8) > b.size())
            throw SceneError(label_ + ": GLB length " + std::to_string(u32(8)) +
                             " exceeds the file size " + std::to_string(b.size()));
        uint64_t json_len = u32(12);
        if (json_len == 0 || 20 + json_len > b.size() || u32(16) != 0x4E4F534Au)
            throw SceneError(label_ + ": bad GLB JSON chunk");
        if (20 + json_len + 8 <= b.size()) {
            uint64_t bin_len = u32(size_t(20 + json_len));
            if (20 + json_len + 8 + bin_len > b.size())
                throw SceneError(label_ + ": GLB binary chunk of " + std::to_string(bin_len) +
                                 " bytes is truncated");
        }
    }

    // ---- accessors ----

    /// Bytes of one element of `view` (checked): offset of element 0 and the stride.
    struct View {
        const unsigned char* data = nullptr;
        size_t stride = 0;
    };

    View checkedView(int view_index, size_t byte_offset, size_t count, size_t elem_size,
                     size_t explicit_stride, const std::string& where) const {
        if (view_index < 0 || size_t(view_index) >= model_.bufferViews.size())
            throw error(where, "bufferView " + std::to_string(view_index) + " out of range (" +
                                   std::to_string(model_.bufferViews.size()) + " bufferViews)");
        const tinygltf::BufferView& bv = model_.bufferViews[size_t(view_index)];
        std::string bv_where = idx("bufferViews", size_t(view_index));
        if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size())
            throw error(bv_where, "buffer " + std::to_string(bv.buffer) + " out of range (" +
                                      std::to_string(model_.buffers.size()) + " buffers)");
        const tinygltf::Buffer& buf = model_.buffers[size_t(bv.buffer)];
        if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
            throw error(bv_where, "bytes [" + std::to_string(bv.byteOffset) + ", " +
                                      std::to_string(bv.byteOffset + bv.byteLength) +
                                      ") exceed buffer of " + std::to_string(buf.data.size()) +
                                      " bytes");
        size_t stride = explicit_stride ? explicit_stride : elem_size;
        if (stride < elem_size)
            throw error(bv_where, "byteStride " + std::to_string(stride) +
                                      " smaller than the element size " +
                                      std::to_string(elem_size));
        if (count > 0) {
            // (count - 1) * stride + elem_size <= byteLength - byte_offset, overflow-safe.
            if (byte_offset > bv.byteLength ||
                (count - 1) > (bv.byteLength - byte_offset) / stride ||
                (count - 1) * stride + elem_size > bv.byteLength - byte_offset)
                throw error(where, std::to_string(count) + " elements of " +
                                       std::to_string(elem_size) + " bytes (stride " +
                                       std::to_string(stride) + ") at offset " +
                                       std::to_string(byte_offset) + " exceed " + bv_where +
                                       " of " + std::to_string(bv.byteLength) + " bytes");
        }
        return View{buf.data.data() + bv.byteOffset + byte_offset, stride};
    }

    static double component(const unsigned char* p, int type, bool normalized) {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                int8_t v;
                std::memcpy(&v, p, 1);
                return normalized ? std::fmax(v / 127.0, -1.0) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return normalized ? *p / 255.0 : *p;
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                int16_t v;
                std::memcpy(&v, p, 2);
                return normalized ? std::fmax(v / 32767.0, -1.0) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t v;
                std::memcpy(&v, p, 2);
                return normalized ? v / 65535.0 : v;
            }
            case TINYGLTF_COMPONENT_TYPE_INT: {
                int32_t v;
                std::memcpy(&v, p, 4);
                return normalized ? std::fmax(v / 2147483647.0, -1.0) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                uint32_t v;
                std::memcpy(&v, p, 4);
                return normalized ? v / 4294967295.0 : v;
            }
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float v;
                std::memcpy(&v, p, 4);
                return v;
            }
            default: {
                double v;
                std::memcpy(&v, p, 8);
                return v;
            }
        }
    }

    /// Accessor `index` as count x components doubles (sparse substitution applied), after
    /// checking its type against `types` (TINYGLTF_TYPE_*) and every byte range.
    std::vector<double> readAccessor(int index, std::initializer_list<int> types,
                                     std::initializer_list<int> component_types,
                                     const std::string& used_by, int* components_out) const {
        if (index < 0 || size_t(index) >= model_.accessors.size())
            throw error(used_by, "accessor " + std::to_string(index) + " out of range (" +
                                     std::to_string(model_.accessors.size()) + " accessors)");
        const tinygltf::Accessor& a = model_.accessors[size_t(index)];
        const std::string where = idx("accessors", size_t(index));
        if (std::find(types.begin(), types.end(), a.type) == types.end())
            throw error(where, "unexpected type " + std::to_string(a.type) + " for " + used_by);
        if (std::find(component_types.begin(), component_types.end(), a.componentType) ==
            component_types.end())
            throw error(where, "unexpected componentType " + std::to_string(a.componentType) +
                                   " for " + used_by);
        const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
        const size_t elem = size_t(ncomp) * size_t(csize);
        // Storage is allocated only after the bytes behind it are known to exist; an
        // accessor without a bufferView (zeros plus sparse values) is bounded explicitly.
        View v;
        if (a.bufferView >= 0) {
            size_t explicit_stride = model_.bufferViews.size() > size_t(a.bufferView)
                                         ? model_.bufferViews[size_t(a.bufferView)].byteStride
                                         : 0;
            v = checkedView(a.bufferView, a.byteOffset, a.count, elem, explicit_stride, where);
        } else if (a.count > kMaxImplicitElements) {
            throw error(where, "count " + std::to_string(a.count) +
                                   " without a bufferView exceeds " +
                                   std::to_string(kMaxImplicitElements));
        }
        std::vector<double> out(a.count * size_t(ncomp), 0.0);
        if (a.bufferView >= 0) {
            for (size_t i = 0; i < a.count; ++i)
                for (int c = 0; c < ncomp; ++c)
                    out[i * size_t(ncomp) + size_t(c)] = component(
                        v.data + i * v.stride + size_t(c * csize), a.componentType, a.normalized);
        }
        if (a.sparse.isSparse) {
            const std::string sw = where + ".sparse";
            if (a.sparse.count < 0 || size_t(a.sparse.count) > a.count)
                throw error(sw, "count " + std::to_string(a.sparse.count) +
                                    " exceeds the accessor count " + std::to_string(a.count));
            const size_t n = size_t(a.sparse.count);
            int itype = a.sparse.indices.componentType;
            if (itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                throw error(sw + ".indices", "componentType " + std::to_string(itype) +
                                                 " is not an unsigned integer type");
            if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
                throw error(sw, "negative byteOffset");
            size_t isize = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(itype)));
            View iv = checkedView(a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset),
                                  n, isize, 0, sw + ".indices");
            View vv = checkedView(a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), n,
                                  elem, 0, sw + ".values");
            for (size_t i = 0; i < n; ++i) {
                double target = component(iv.data + i * isize, itype, false);
                if (target >= double(a.count))
                    throw error(sw + ".indices", "index " + std::to_string(size_t(target)) +
                                                     " out of range (" + std::to_string(a.count) +
                                                     " elements)");
                for (int c = 0; c < ncomp; ++c)
                    out[size_t(target) * size_t(ncomp) + size_t(c)] = component(
                        vv.data + i * elem + size_t(c * csize), a.componentType, a.normalized);
            }
        }
        for (size_t i = 0; i < out.size(); ++i)
            if (!std::isfinite(out[i]) || std::fabs(out[i]) > 3.0e38)
                throw error(where, "non-finite value in element " +
                                       std::to_string(i / size_t(ncomp)) + " (used by " + used_by +
                                       ")");
        if (components_out) *components_out = ncomp;
        return out;
    }

    // ---- materials and textures ----

    static double extensionNumber(const tinygltf::ExtensionMap& ext, const char* name,
                                  const char* key, double fallback) {
        auto it = ext.find(name);
        if (it == ext.end() || !it->second.IsObject() || !it->second.Has(key)) return fallback;
        const tinygltf::Value& v = it->second.Get(key);
        return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
    }

    int32_t textureId(int gltf_texture, const std::string& where) {
        if (gltf_texture < 0) return -1;
        if (size_t(gltf_texture) >= model_.textures.size())
            throw error(where, "texture " + std::to_string(gltf_texture) + " out of range (" +
                                   std::to_string(model_.textures.size()) + " textures)");
        int32_t& id = texture_ids_[size_t(gltf_texture)];
        if (id >= 0) return id;
        int source = model_.textures[size_t(gltf_texture)].source;
        std::string tw = idx("textures", size_t(gltf_texture));
        if (source < 0 || size_t(source) >= model_.images.size())
            throw error(tw, "image " + std::to_string(source) + " out of range (" +
                                std::to_string(model_.images.size()) + " images)");
        const tinygltf::Image& img = model_.images[size_t(source)];
        std::string iw = idx("images", size_t(source));
        if (img.width <= 0 || img.height <= 0 || img.component < 1 || img.component > 4 ||
            (img.bits != 8 && img.bits != 16))
            throw error(iw, "image was not decoded (" + std::to_string(img.width) + "x" +
                                std::to_string(img.height) + ", " + std::to_string(img.component) +
                                " channels, " + std::to_string(img.bits) + " bits)");
        const size_t pixels = size_t(img.width) * size_t(img.height);
        const size_t bpc = size_t(img.bits / 8);
        if (img.image.size() < pixels * size_t(img.component) * bpc)
            throw error(iw, "decoded image data is short");
        Texture t;
        t.name = img.name.empty() ? (img.uri.size() < 200 ? img.uri : iw) : img.name;
        if (t.name.empty() || t.name.rfind("data:", 0) == 0) t.name = iw;
        t.width = img.width;
        t.height = img.height;
        t.rgba8.resize(pixels * 4);
        for (size_t i = 0; i < pixels; ++i) {
            uint8_t c[4] = {0, 0, 0, 255};
            for (int k = 0; k < img.component; ++k) {
                const unsigned char* s = &img.image[(i * size_t(img.component) + size_t(k)) * bpc];
                c[k] = bpc == 1 ? s[0] : uint8_t((uint16_t(s[0]) | uint16_t(s[1]) << 8) >> 8);
            }
            uint8_t* d = &t.rgba8[i * 4];
            if (img.component <= 2) {  // grey (+ alpha)
                d[0] = d[1] = d[2] = c[0];
                d[3] = img.component == 2 ? c[1] : 255;
            } else {  // RGB gets alpha 255
                d[0] = c[0];
                d[1] = c[1];
                d[2] = c[2];
                d[3] = c[3];
            }
        }
        scene_.textures.push_back(std::move(t));
        id = int32_t(scene_.textures.size() - 1);
        return id;
    }

    void convertMaterial(size_t i) {
        const tinygltf::Material& g = model_.materials[i];
        const std::string where = idx("materials", i);
        const auto& pbr = g.pbrMetallicRoughness;
        Material m;
        m.name = g.name.empty() ? where : g.name;
        glm::vec3 base(1.0f);
        if (pbr.baseColorFactor.size() >= 3)
            base = glm::vec3(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                             float(pbr.baseColorFactor[2]));
        float metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
        float roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
        if (!std::isfinite(pbr.metallicFactor) || !std::isfinite(pbr.roughnessFactor))
            throw error(where, "non-finite metallic or roughness factor");
        m.diffuse = base;
        m.metallic = metallic;
        m.roughness = roughness;
        m.reflectivity = metallic * (1.0f - roughness);
        m.specular = glm::mix(glm::vec3(0.04f), base, metallic) * (1.0f - roughness);
        float alpha = roughness * roughness;
        float shin = alpha > 0.0f ? 2.0f / (alpha * alpha) - 2.0f : 10000.0f;
        m.shininess = std::clamp(std::isfinite(shin) ? shin : 10000.0f, 1.0f, 10000.0f);
        if (g.emissiveFactor.size() >= 3) {
            float strength = float(extensionNumber(g.extensions, "KHR_materials_emissive_strength",
                                                   "emissiveStrength", 1.0));
            m.emission = glm::vec3(float(g.emissiveFactor[0]), float(g.emissiveFactor[1]),
                                   float(g.emissiveFactor[2])) *
                         strength;
        }
        m.transmission =
            std::clamp(float(extensionNumber(g.extensions, "KHR_materials_transmission",
                                             "transmissionFactor", 0.0)),
                       0.0f, 1.0f);
        m.ior = float(extensionNumber(g.extensions, "KHR_materials_ior", "ior", 1.5));
        if (!(m.ior > 0.0f)) throw error(where, "KHR_materials_ior: ior must be positive");
        if (pbr.baseColorTexture.index >= 0 && pbr.baseColorTexture.texCoord != 0)
            scene_.warnings.push_back(label_ + ": " + where + ": baseColorTexture uses TEXCOORD_" +
                                      std::to_string(pbr.baseColorTexture.texCoord) +
                                      "; only TEXCOORD_0 is loaded");
        m.diffuse_texture =
            textureId(pbr.baseColorTexture.index, where + ".pbrMetallicRoughness.baseColorTexture");
        scene_.materials.push_back(m);
    }

    // ---- animations ----

    /// Every channel of every animation that targets a node of the scene (translation,
    /// rotation, scale; LINEAR or STEP). A "weights" channel (morph targets) is skipped with a
    /// warning; CUBICSPLINE interpolation is refused.
    void readAnimations() {
        for (size_t a = 0; a < model_.animations.size(); ++a) {
            const tinygltf::Animation& anim = model_.animations[a];
            for (size_t c = 0; c < anim.channels.size(); ++c) {
                const tinygltf::AnimationChannel& ch = anim.channels[c];
                const std::string where =
                    idx("animations", a) + ".channels[" + std::to_string(c) + "]";
                if (ch.target_path == "weights") {
                    scene_.warnings.push_back(label_ + ": " + where +
                                              ": morph-target weights are not supported; "
                                              "channel skipped");
                    continue;
                }
                AnimationChannel out;
                out.name = where;
                if (ch.target_path == "translation") out.path = AnimationPath::Translation;
                else if (ch.target_path == "rotation") out.path = AnimationPath::Rotation;
                else if (ch.target_path == "scale") out.path = AnimationPath::Scale;
                else
                    throw error(where + ".target.path", "'" + ch.target_path +
                                                            "', expected translation, rotation, "
                                                            "scale or weights");
                if (ch.target_node < 0 || size_t(ch.target_node) >= model_.nodes.size())
                    throw error(where + ".target.node",
                                "node " + std::to_string(ch.target_node) + " out of range (" +
                                    std::to_string(model_.nodes.size()) + " nodes)");
                const int32_t node = scene_node_of_[size_t(ch.target_node)];
                if (node < 0) continue;  // a node outside the rendered scene
                if (scene_.nodes[size_t(node)].has_matrix)
                    throw error(where, "animates " + idx("nodes", size_t(ch.target_node)) +
                                           ", which has a matrix (glTF allows TRS only on "
                                           "animated nodes)");
                out.node = uint32_t(node);
                if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size())
                    throw error(where + ".sampler", "sampler " + std::to_string(ch.sampler) +
                                                        " out of range (" +
                                                        std::to_string(anim.samplers.size()) +
                                                        " samplers)");
                const tinygltf::AnimationSampler& sm = anim.samplers[size_t(ch.sampler)];
                const std::string sw = idx("animations", a) + ".samplers[" +
                                       std::to_string(ch.sampler) + "]";
                if (sm.interpolation == "CUBICSPLINE")
                    throw error(sw + ".interpolation",
                                "CUBICSPLINE is not supported (LINEAR and STEP are)");
                if (sm.interpolation == "STEP") out.interpolation = Interpolation::Step;
                else if (sm.interpolation.empty() || sm.interpolation == "LINEAR")
                    out.interpolation = Interpolation::Linear;
                else
                    throw error(sw + ".interpolation", "'" + sm.interpolation +
                                                           "', expected LINEAR or STEP");
                out.times = readAccessor(sm.input, {TINYGLTF_TYPE_SCALAR},
                                         {TINYGLTF_COMPONENT_TYPE_FLOAT}, sw + ".input", nullptr);
                for (size_t k = 0; k < out.times.size(); ++k)
                    if (!std::isfinite(out.times[k]) || (k > 0 && out.times[k] < out.times[k - 1]))
                        throw error(sw + ".input", "key times must be finite and non-decreasing "
                                                   "(key " + std::to_string(k) + ")");
                const bool rotation = out.path == AnimationPath::Rotation;
                const int width = rotation ? 4 : 3;
                const std::vector<double> v = readAccessor(
                    sm.output, {rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3},
                    {TINYGLTF_COMPONENT_TYPE_FLOAT}, sw + ".output", nullptr);
                if (v.size() != out.times.size() * size_t(width) || out.times.empty())
                    throw error(sw, std::to_string(v.size() / size_t(width)) + " values for " +
                                        std::to_string(out.times.size()) + " key times");
                for (size_t k = 0; k < out.times.size(); ++k) {
                    glm::dvec4 x(v[k * width], v[k * width + 1], v[k * width + 2],
                                 rotation ? v[k * width + 3] : 0.0);
                    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z) ||
                        !std::isfinite(x.w) || (rotation && !(glm::length(x) > 0.0)))
                        throw error(sw + ".output", "key " + std::to_string(k) +
                                                        (rotation ? ": not a finite non-zero "
                                                                    "quaternion"
                                                                  : ": not finite"));
                    out.values.push_back(x);
                }
                scene_.animations.push_back(std::move(out));
            }
        }
    }

    // ---- node hierarchy ----

    /// The node's local transform as a SceneNode (its matrix, or the TRS parts present).
    static SceneNode sceneNode(const tinygltf::Node& n, const std::string& where,
                               const GltfReader& self) {
        SceneNode sn;
        sn.name = where;
        if (!n.matrix.empty()) {
            if (n.matrix.size() != 16) throw self.error(where, "matrix needs 16 numbers");
            sn.has_matrix = true;
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) sn.matrix[c][r] = n.matrix[size_t(c * 4 + r)];  // column-major
            return sn;
        }
        if (!n.translation.empty()) {
            if (n.translation.size() != 3) throw self.error(where, "translation needs 3 numbers");
            sn.has_translation = true;
            sn.translation = glm::dvec3(n.translation[0], n.translation[1], n.translation[2]);
        }
        if (!n.rotation.empty()) {
            if (n.rotation.size() != 4) throw self.error(where, "rotation needs 4 numbers");
            sn.has_rotation = true;
            sn.rotation = glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // w, x, y, z
            if (!(glm::length(sn.rotation) > 0.0)) throw self.error(where, "zero rotation quaternion");
        }
        if (!n.scale.empty()) {
            if (n.scale.size() != 3) throw self.error(where, "scale needs 3 numbers");
            sn.has_scale = true;
            sn.scale = glm::dvec3(n.scale[0], n.scale[1], n.scale[2]);
        }
        return sn;
    }

    /// glTF 2.0 (3.5.3): "the node hierarchy MUST be a set of disjoint strict trees", so no node
    /// has two parents and none is its own ancestor. Checked up front, with the rule named,
    /// before anything is instanced. Returns each node's parent (-1 for none).
    std::vector<int> checkHierarchy() const {
        const size_t n = model_.nodes.size();
        std::vector<int> parent(n, -1);
        for (size_t i = 0; i < n; ++i) {
            const std::vector<int>& children = model_.nodes[i].children;
            for (size_t k = 0; k < children.size(); ++k) {
                const int c = children[k];
                const std::string where = idx("nodes", i) + ".children[" + std::to_string(k) + "]";
                if (c < 0 || size_t(c) >= n)
                    throw error(where, "node " + std::to_string(c) + " out of range (" +
                                           std::to_string(n) + " nodes)");
                if (parent[size_t(c)] >= 0)
                    throw error(idx("nodes", size_t(c)),
                                "the node has two parents (" + idx("nodes", size_t(parent[size_t(c)])) +
                                    " and " + idx("nodes", i) +
                                    "); glTF requires the node hierarchy to be disjoint strict trees");
                parent[size_t(c)] = int(i);
            }
        }
        // With one parent each, a node is its own ancestor only on a loop of parent links.
        std::vector<uint8_t> state(n, 0);  // 0 unseen, 1 on the current parent walk, 2 done
        for (size_t i = 0; i < n; ++i) {
            size_t j = i;
            while (state[j] == 0) {
                state[j] = 1;
                if (parent[j] < 0) break;
                j = size_t(parent[j]);
            }
            if (state[j] == 1 && parent[j] >= 0)
                throw error(idx("nodes", j), "the node hierarchy has a cycle (the node is its own ancestor)");
            for (size_t k = i; state[k] == 1; k = size_t(parent[k])) {
                state[k] = 2;
                if (parent[k] < 0) break;
            }
        }
        return parent;
    }

    void traverse() {
        const std::vector<int> parent = checkHierarchy();
        scene_node_of_.assign(model_.nodes.size(), -1);
        std::vector<int> roots;
        if (!model_.scenes.empty()) {
            size_t s = model_.defaultScene >= 0 ? size_t(model_.defaultScene) : 0;
            if (s >= model_.scenes.size())
                throw error("scene", "scene " + std::to_string(s) + " out of range (" +
                                         std::to_string(model_.scenes.size()) + " scenes)");
            roots = model_.scenes[s].nodes;
        } else {
            // No scene: every node that is nobody's child is a root.
            for (size_t i = 0; i < model_.nodes.size(); ++i)
                if (parent[i] < 0) roots.push_back(int(i));
        }
        for (int r : roots) visitTree(r, "scenes.nodes");
    }

    /// Instance the tree below `root` depth first (an explicit stack: a legal chain of any
    /// length is no deeper for the program than a flat list).
    void visitTree(int root, const std::string& from) {
        if (root < 0 || size_t(root) >= model_.nodes.size())
            throw error(from, "node " + std::to_string(root) + " out of range (" +
                                  std::to_string(model_.nodes.size()) + " nodes)");
        struct Pending {
            int node;
            glm::dmat4 parent_world;
            int32_t parent;  ///< the parent's Scene::nodes index
        };
        std::vector<Pending> stack{{root, glm::dmat4(1.0), -1}};
        while (!stack.empty()) {
            const Pending p = stack.back();
            stack.pop_back();
            const glm::dmat4 world = visitNode(p.node, p.parent_world, p.parent);
            const int32_t self = int32_t(scene_.nodes.size() - 1);
            const std::vector<int>& children = model_.nodes[size_t(p.node)].children;
            for (auto c = children.rbegin(); c != children.rend(); ++c)
                stack.push_back({*c, world, self});
        }
    }

    /// One node: its world transform from the parent's, and its mesh, camera and light.
    /// It becomes the next Scene::nodes entry, below `parent_node` (-1: a root).
    glm::dmat4 visitNode(int node_index, const glm::dmat4& parent, int32_t parent_node) {
        const std::string where = idx("nodes", size_t(node_index));
        if (++nodes_visited_ > 10000000) throw error(where, "too many node instances");
        const tinygltf::Node& n = model_.nodes[size_t(node_index)];
        SceneNode sn = sceneNode(n, where, *this);
        sn.parent = parent_node;
        glm::dmat4 world = parent * nodeLocalMatrix(sn);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                if (!std::isfinite(world[c][r])) throw error(where, "non-finite transform");
        scene_node_of_[size_t(node_index)] = int32_t(scene_.nodes.size());
        scene_.nodes.push_back(sn);
        if (n.mesh >= 0) scene_.nodes.back().object = int32_t(addMesh(n.mesh, world, where));
        if (n.camera >= 0) addCamera(n.camera, world, where);
        auto ext = n.extensions.find("KHR_lights_punctual");
        if (ext != n.extensions.end() && ext->second.IsObject() && ext->second.Has("light")) {
            const tinygltf::Value& l = ext->second.Get("light");
            if (!l.IsNumber())
                throw error(where + ".extensions.KHR_lights_punctual", "light is not a number");
            addLight(l.GetNumberAsInt(), world, where);
        }
        return world;
    }

    void addCamera(int camera, const glm::dmat4& world, const std::string& where) {
        if (size_t(camera) >= model_.cameras.size())
            throw error(where, "camera " + std::to_string(camera) + " out of range (" +
                                   std::to_string(model_.cameras.size()) + " cameras)");
        const tinygltf::Camera& c = model_.cameras[size_t(camera)];
        if (c.type != "perspective") return;
        const std::string cw = idx("cameras", size_t(camera));
        double yfov = c.perspective.yfov;
        if (!(yfov > 0.0 && yfov < M_PI))
            throw error(cw, "yfov " + std::to_string(yfov) + " out of range (0, pi)");
        Camera cam;
        glm::dvec3 eye(world * glm::dvec4(0, 0, 0, 1));
        glm::dvec3 fwd(world * glm::dvec4(0, 0, -1, 0));
        glm::dvec3 up(world * glm::dvec4(0, 1, 0, 0));
        if (!(glm::length(fwd) > 0.0)) throw error(where, "camera transform is singular");
        cam.from = glm::vec3(eye);
        cam.at = glm::vec3(eye + glm::normalize(fwd));
        cam.up = glm::vec3(up);
        cam.fov_y_deg = float(glm::degrees(yfov));
        cam.height = 512;
        double aspect = c.perspective.aspectRatio;
        cam.width =
            (aspect > 0.0 && aspect < 100.0) ? std::max(1, int(std::lround(512 * aspect))) : 512;
        cameras_.push_back(cam);
    }

    void addLight(int light, const glm::dmat4& world, const std::string& where) {
        if (light < 0 || size_t(light) >= model_.lights.size())
            throw error(where + ".extensions.KHR_lights_punctual",
                        "light " + std::to_string(light) + " out of range (" +
                            std::to_string(model_.lights.size()) + " lights)");
        const tinygltf::Light& g = model_.lights[size_t(light)];
        const std::string lw =
            "extensions.KHR_lights_punctual.lights[" + std::to_string(light) + "]";
        Light l;
        glm::vec3 colour(1.0f);
        if (g.color.size() >= 3)
            colour = glm::vec3(float(g.color[0]), float(g.color[1]), float(g.color[2]));
        l.intensity = colour * float(g.intensity);
        l.position = glm::vec3(world * glm::dvec4(0, 0, 0, 1));
        glm::dvec3 dir(world * glm::dvec4(0, 0, -1, 0));
        if (!(glm::length(dir) > 0.0)) throw error(where, "light transform is singular");
        l.direction = glm::vec3(glm::normalize(dir));
        l.inverse_square = true;
        if (g.type == "point") {
            l.type = LightType::Point;
        } else if (g.type == "spot") {
            l.type = LightType::Spot;
            l.inner_cone_cos = float(std::cos(g.spot.innerConeAngle));
            l.outer_cone_cos = float(std::cos(g.spot.outerConeAngle));
        } else if (g.type == "directional") {
            l.type = LightType::Directional;
            l.inverse_square = false;
        } else {
            throw error(lw, "unknown light type '" + g.type + "'");
        }
        scene_.lights.push_back(l);
    }

    static const char* modeName(int mode) {
        switch (mode) {
            case TINYGLTF_MODE_POINTS:
                return "POINTS";
            case TINYGLTF_MODE_LINE:
                return "LINES";
            case TINYGLTF_MODE_LINE_LOOP:
                return "LINE_LOOP";
            case TINYGLTF_MODE_LINE_STRIP:
                return "LINE_STRIP";
            case TINYGLTF_MODE_TRIANGLE_STRIP:
                return "TRIANGLE_STRIP";
            case TINYGLTF_MODE_TRIANGLE_FAN:
                return "TRIANGLE_FAN";
            default:
                return "unknown";
        }
    }

    /// Place the mesh's object (read at its first use) by `world`; returns the object.
    uint32_t addMesh(int mesh, const glm::dmat4& world, const std::string& node_where) {
        if (size_t(mesh) >= model_.meshes.size())
            throw error(node_where, "mesh " + std::to_string(mesh) + " out of range (" +
                                        std::to_string(model_.meshes.size()) + " meshes)");
        const MeshObject& mo = meshObject(mesh);
        for (const std::string& w : mo.skipped) {
            scene_.warnings.push_back(w);
            ++scene_.stats.primitives_skipped;
        }
        if (!placeObject(scene_, mo.object, world, node_where)) {
            ++scene_.stats.singular_instances;
            scene_.warnings.push_back(label_ + ": " + node_where +
                                      ": singular transform; its mesh is kept in the flattened "
                                      "scene only, not as an instance");
        }
        return mo.object;
    }

    /// A mesh as an object: its TRIANGLES primitives' triangles in mesh space, and the
    /// warnings of the primitives it skips (repeated for every node that uses it).
    struct MeshObject {
        uint32_t object = 0;
        std::vector<std::string> skipped;
    };

    /// The object of glTF mesh `mesh`, read at its first use.
    const MeshObject& meshObject(int mesh) {
        auto found = mesh_objects_.find(mesh);
        if (found != mesh_objects_.end()) return found->second;
        const tinygltf::Mesh& gm = model_.meshes[size_t(mesh)];
        MeshObject mo;
        mo.object = uint32_t(scene_.objects.size());
        SceneObject object;
        object.name = gm.name.empty() ? idx("meshes", size_t(mesh)) : gm.name;
        for (size_t p = 0; p < gm.primitives.size(); ++p) {
            const tinygltf::Primitive& prim = gm.primitives[p];
            const std::string pw =
                idx("meshes", size_t(mesh)) + ".primitives[" + std::to_string(p) + "]";
            if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
                mo.skipped.push_back(label_ + ": " + pw + " (mesh '" + gm.name + "'): mode " +
                                     std::to_string(prim.mode) + " (" + modeName(prim.mode) +
                                     ") is not supported; primitive skipped");
                continue;
            }
            auto pos_it = prim.attributes.find("POSITION");
            if (pos_it == prim.attributes.end()) throw error(pw, "no POSITION attribute");
            std::vector<double> pos =
                readAccessor(pos_it->second, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT},
                             pw + ".attributes.POSITION", nullptr);
            const size_t nv = pos.size() / 3;
            std::vector<double> nrm, uv;
            auto n_it = prim.attributes.find("NORMAL");
            if (n_it != prim.attributes.end()) {
                nrm = readAccessor(n_it->second, {TINYGLTF_TYPE_VEC3},
                                   {TINYGLTF_COMPONENT_TYPE_FLOAT}, pw + ".attributes.NORMAL",
                                   nullptr);
                if (nrm.size() / 3 != nv)
                    throw error(idx("accessors", size_t(n_it->second)),
                                "NORMAL count " + std::to_string(nrm.size() / 3) +
                                    " differs from POSITION count " + std::to_string(nv));
            }
            auto t_it = prim.attributes.find("TEXCOORD_0");
            if (t_it != prim.attributes.end()) {
                uv = readAccessor(
                    t_it->second, {TINYGLTF_TYPE_VEC2},
                    {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                    pw + ".attributes.TEXCOORD_0", nullptr);
                if (uv.size() / 2 != nv)
                    throw error(idx("accessors", size_t(t_it->second)),
                                "TEXCOORD_0 count " + std::to_string(uv.size() / 2) +
                                    " differs from POSITION count " + std::to_string(nv));
            }
            std::vector<uint32_t> indices;
            if (prim.indices >= 0) {
                std::vector<double> raw = readAccessor(
                    prim.indices, {TINYGLTF_TYPE_SCALAR},
                    {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_COMPONENT_TYPE_BYTE,
                     TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_COMPONENT_TYPE_INT},
                    pw + ".indices", nullptr);
                indices.reserve(raw.size());
                for (double v : raw) {
                    if (v < 0.0 || v >= double(nv))
                        throw error(idx("accessors", size_t(prim.indices)),
                                    "index " + std::to_string(int64_t(v)) + " out of range (" +
                                        std::to_string(nv) + " vertices)");
                    indices.push_back(uint32_t(v));
                }
            } else {
                indices.resize(nv);
                for (size_t i = 0; i < nv; ++i) indices[i] = uint32_t(i);
            }
            if (indices.size() % 3 != 0)
                throw error(
                    prim.indices >= 0 ? idx("accessors", size_t(prim.indices)) : pw,
                    std::to_string(indices.size()) + " vertices do not make whole triangles");
            uint32_t material;
            if (prim.material >= 0) {
                if (size_t(prim.material) >= model_.materials.size())
                    throw error(pw, "material " + std::to_string(prim.material) +
                                        " out of range (" +
                                        std::to_string(model_.materials.size()) + " materials)");
                material = uint32_t(prim.material);
            } else {
                material = defaultMaterial();
            }
            for (size_t t = 0; t < indices.size(); t += 3)
                object.triangles.push_back(objectTriangle(pos, nrm, uv, indices, t, material));
        }
        scene_.objects.push_back(std::move(object));
        return mesh_objects_.emplace(mesh, std::move(mo)).first->second;
    }

    /// Triangle t of a primitive in the mesh's own space, corners in the file's order.
    static Triangle objectTriangle(const std::vector<double>& pos, const std::vector<double>& nrm,
                                   const std::vector<double>& uv,
                                   const std::vector<uint32_t>& indices, size_t t,
                                   uint32_t material) {
        Triangle tri;
        for (int k = 0; k < 3; ++k) {
            const size_t v = indices[t + size_t(k)];
            tri.p[k] = glm::vec3(float(pos[v * 3]), float(pos[v * 3 + 1]), float(pos[v * 3 + 2]));
            tri.n[k] = nrm.empty() ? glm::vec3(0.0f)
                                   : glm::vec3(float(nrm[v * 3]), float(nrm[v * 3 + 1]),
                                               float(nrm[v * 3 + 2]));
            tri.uv[k] = uv.empty() ? glm::vec2(0.0f)
                                   : glm::vec2(float(uv[v * 2]), float(uv[v * 2 + 1]));
        }
        tri.material = material;
        return tri;
    }

    uint32_t defaultMaterial() {
        if (default_material_ < 0) {
            Material m;  // glTF's default material: white, metallic 1, roughness 1
            m.name = "gltf_default";
            m.diffuse = glm::vec3(1.0f);
            m.metallic = 1.0f;
            m.roughness = 1.0f;
            m.specular = glm::vec3(0.0f);
            m.shininess = 1.0f;
            scene_.materials.push_back(m);
            default_material_ = int64_t(scene_.materials.size() - 1);
        }
        return uint32_t(default_material_);
    }

    std::string path_, label_;
    LoadOptions options_;
    tinygltf::Model model_;
    Scene scene_;
    std::vector<int32_t> texture_ids_;
    std::vector<Camera> cameras_;
    int64_t default_material_ = -1;
    uint64_t nodes_visited_ = 0;
    std::map<int, MeshObject> mesh_objects_;  ///< glTF mesh -> its object, once read
    std::vector<int32_t> scene_node_of_;      ///< glTF node -> Scene::nodes index, -1 unvisited
};

}  // namespace

Scene loadGltf(const std::string& path, const LoadOptions& options) {
    return GltfReader(path, options).read();
}

}  // namespace rtsim
