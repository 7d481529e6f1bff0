// The chip's triangle records, as laid out in the memory image. Intersection data is kept
// apart from shading data, as RTRT did, so that traversal and intersection fetch only what
// the intersection test reads.
#pragma once

#include <cstdint>
#include <cstring>

#include <glm/glm.hpp>

namespace rtsim {

/// Intersection record for the watertight and Möller–Trumbore tests: the three vertices.
/// 36 bytes of data + 4-byte triangle id, padded to 48 bytes (RTRT's 37 → 48 alignment).
struct TriangleRecord {
    glm::vec3 v0, v1, v2;
    uint32_t id = 0;
    uint32_t pad[2] = {0, 0};
};
static_assert(sizeof(TriangleRecord) == 48, "triangle records are 48 bytes");

/// Intersection record for the SaarCOR-style unit-triangle test: the rows of the affine map
/// M (3x4) taking world space to the triangle's unit space, where the triangle is
/// (0,0,0), (1,0,0), (0,1,0) and its plane is z = 0. 48 bytes, no padding.
struct UnitTriangleRecord {
    float m[3][4];
};
static_assert(sizeof(UnitTriangleRecord) == 48, "unit-triangle records are 48 bytes");

inline constexpr uint32_t kTriangleRecordBytes = 48;

/// Shading record, one per triangle: per-vertex normals and texture coordinates and the
/// material index. 64 bytes.
struct ShadingRecord {
    glm::vec3 n0, n1, n2;
    glm::vec2 uv0, uv1, uv2;
    uint32_t material = 0;
};
static_assert(sizeof(ShadingRecord) == 64, "shading records are 64 bytes");

/// Material record as the shading unit reads it. 64 bytes.
struct MaterialRecord {
    glm::vec3 diffuse;       ///< Lambert albedo (linear RGB)
    glm::vec3 specular;      ///< Blinn-Phong specular colour
    glm::vec3 emission;      ///< emitted radiance
    float shininess;         ///< Blinn-Phong exponent
    float reflectivity;      ///< weight of the mirror reflection ray [0, 1]
    float transmission;      ///< weight of the refraction ray [0, 1]
    float ior;               ///< index of refraction of the inside
    int32_t diffuse_texture; ///< texture index, -1 for none
    uint32_t pad[2];
};
static_assert(sizeof(MaterialRecord) == 64, "material records are 64 bytes");

/// Texture header record: the texels follow as RGBA8 (sRGB-encoded colour), row-major,
/// starting at `texel_offset` bytes from the start of the texture section. 16 bytes.
struct TextureRecord {
    uint32_t width;
    uint32_t height;
    uint32_t texel_offset;
    uint32_t pad;
};
static_assert(sizeof(TextureRecord) == 16, "texture records are 16 bytes");

/// Plain-old-data record <-> little-endian bytes (x86-64 and the chip are both little-endian).
template <class Record>
inline Record decodeRecord(const uint8_t* bytes) {
    Record r;
    std::memcpy(&r, bytes, sizeof(Record));
    return r;
}
template <class Record>
inline void encodeRecord(const Record& r, uint8_t* bytes) {
    std::memcpy(bytes, &r, sizeof(Record));
}

}  // namespace rtsim
