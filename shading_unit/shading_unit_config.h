// The configuration of the ray generation and shading unit (RGS), and the frame "registers"
// the host loads into it before a frame (camera, lights, section addresses). Fields with a
// parameter key are declared to the registry by ShadingUnitConfig::declareParams, the one place
// of their range, unit and description; their defaults are the initialisers here.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "datapath/camera.h"
#include "datapath/number_format.h"
#include "datapath/shading.h"

namespace rtsim::rtl {
class ParamRegistry;
}

namespace rtsim::rgs {

/// Order in which a pipeline walks its tiles (packets of primary rays).
enum class TileOrder {
    Scanline,  ///< row by row, left to right
    Morton,    ///< Z-order over the tile grid (better cache locality)
};

struct ShadingUnitConfig {
    /// Rays per packet P, a square tile of pixels (1x1, 2x2, 4x4 or 8x8). Key "packet.rays"
    /// (the traversal unit's lanes follow).
    uint32_t packet_rays = 64;
    /// Tile order; key "packet.tile_order".
    TileOrder tile_order = TileOrder::Scanline;
    /// Primary rays generated per cycle (a packet of n rays, its lanes inside the image,
    /// takes ceil(n / rate) cycles).
    uint32_t rays_per_cycle = 4;
    /// Lanes shaded per cycle (hit points, light samples and secondary rays computed).
    uint32_t shade_lanes_per_cycle = 4;
    /// Cycles of the shading pipeline, from a lane's data being complete to its results
    /// (spawned rays, pixel colour) being available.
    uint32_t shade_latency = 16;
    /// Primary packets in flight at once, each with the secondary packets of its ray trees
    /// (the RGS's ray-tree storage): a tree holds its slot from the start of its generation
    /// until its last pixel write is acknowledged.
    uint32_t packets_in_flight = 16;
    /// Read requests the RGS keeps outstanding to its shading cache, and separately to its
    /// texture cache (one line piece each).
    uint32_t requests_in_flight = 16;

    /// Line sizes of the shading and texture caches and the framebuffer write granule, in
    /// bytes (powers of two, 16 .. 256). Not parameters: the builder copies them.
    uint32_t shading_line_bytes = 64;
    uint32_t texture_line_bytes = 64;
    uint32_t framebuffer_write_bytes = 64;

    /// Checks the fields that are not keys of their own (the line sizes; the registry checks
    /// the keys): throws rtl::ConfigError naming `prefix` and the field.
    void validate(const std::string& prefix) const;

    /// Declare rays_per_cycle, shade_lanes_per_cycle, shade_latency, packets_in_flight and
    /// requests_in_flight under `prefix` (e.g. "shading") and packet_rays / tile_order as
    /// "packet.rays" / "packet.tile_order", bound to the fields of `cfg` (defaults set now).
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                              ShadingUnitConfig& cfg);
};

/// The frame's registers: loaded by the host before the frame, read-only for the chip.
/// Section bases are byte addresses of the memory image (scene/memory_image.h).
struct ShadingFrame {
    Camera camera;                      ///< width x height pixels
    std::vector<ShadingLight> lights;   ///< in scene order (direct light is summed in it)
    glm::vec3 background{0.0f};         ///< radiance of a miss (missRadiance)
    bool shadows = false;               ///< Effects: trace shadow rays
    bool reflection = false;            ///< Effects: spawn reflection rays
    bool refraction = false;            ///< Effects: spawn refraction rays
    bool textures = false;              ///< Effects: sample diffuse textures
    bool head_light = false;            ///< Effects: no lights, a light at each ray's origin
    int max_depth = 1;                  ///< ray tree depth bound (primary = 1)

    /// 48-byte records whose first 36 bytes are the triangle's vertices v0, v1, v2 (the
    /// "triangles" section for vertex records, the "vertices" section for unit-triangle
    /// records), record i at vertices_base + 48 * i.
    uint64_t vertices_base = 0;
    uint64_t shading_base = 0;      ///< "shading": 64-byte ShadingRecord per triangle
    uint64_t materials_base = 0;    ///< "materials": 64-byte MaterialRecord per material
    uint32_t material_count = 0;    ///< materials in the section (others: the default one)
    uint64_t textures_base = 0;     ///< "textures": 16-byte TextureRecord headers, then texels
    uint32_t texture_count = 0;     ///< textures in the section
    uint64_t framebuffer_base = 0;  ///< "framebuffer": RGBA32F, row-major, y = 0 the top row
    /// Two-level image: hits carry their instance (PacketResult::instance); a hit lane reads
    /// the 144-byte instance record at instances_base + 144 * instance first, then its
    /// object's records at record_base + (prim - first_triangle), taken to world space.
    bool two_level = false;
    uint64_t instances_base = 0;    ///< "instances" (two_level)

    /// This unit renders the tiles at walk positions k with k % pipelines == pipeline, in tile
    /// order (the walk: every tile in tile_order, or sample_positions when it is not empty).
    uint32_t pipeline = 0;
    uint32_t pipelines = 1;
    /// Sampled simulation (sim/fidelity/sampling/sampling.h): the positions in the frame's tile order that the
    /// frame renders, strictly ascending (entry j is walk position j); empty: every tile.
    std::vector<uint32_t> sample_positions;
    /// The intersection unit's number format (intersection.format) when it is not the float
    /// datapath: secondary-ray origins move by at least its steps (offsetRayOrigin).
    std::optional<NumberFormat> test_format;
};

}  // namespace rtsim::rgs
