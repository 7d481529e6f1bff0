// ShadingUnitConfig: range checks and the declaration to the parameter registry.
#include <string>

#include "rtl_model/params.h"
#include "shading_unit/shading_unit_config.h"

namespace rtsim::rgs {

namespace {

bool isPowerOfTwo(uint32_t v) {
    return v != 0 && (v & (v - 1)) == 0;
}

}  // namespace

void ShadingUnitConfig::validate(const std::string& prefix) const {
    auto fail = [&](const std::string& field, const std::string& what) {
        throw rtl::ConfigError(field + ": " + what);
    };
    const std::string p = prefix + ".";
    if (packet_rays != 1 && packet_rays != 4 && packet_rays != 16 && packet_rays != 64)
        fail("packet.rays",
             "expected 1, 4, 16 or 64 (square tiles), got " + std::to_string(packet_rays));
    if (tile_order != TileOrder::Scanline && tile_order != TileOrder::Morton)
        fail("packet.tile_order", "expected scanline or morton");
    auto range = [&](const char* field, uint32_t v, uint32_t lo, uint32_t hi) {
        if (v < lo || v > hi)
            fail(p + field, "expected " + std::to_string(lo) + ".." + std::to_string(hi) +
                                ", got " + std::to_string(v));
    };
    range("rays_per_cycle", rays_per_cycle, 1, 64);
    range("shade_lanes_per_cycle", shade_lanes_per_cycle, 1, 64);
    range("shade_latency", shade_latency, 1, 256);
    range("packets_in_flight", packets_in_flight, 1, 256);
    range("requests_in_flight", requests_in_flight, 1, 256);
    auto line = [&](const char* field, uint32_t v) {
        if (v < 16 || v > 256 || !isPowerOfTwo(v))
            fail(p + field, "expected a power of two in 16..256, got " + std::to_string(v));
    };
    line("shading_line_bytes", shading_line_bytes);
    line("texture_line_bytes", texture_line_bytes);
    line("framebuffer_write_bytes", framebuffer_write_bytes);
}

void ShadingUnitConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                      ShadingUnitConfig& cfg) {
    const ShadingUnitConfig def;
    reg.addUInt("packet.rays", cfg.packet_rays, def.packet_rays, 1, 64, "rays",
                "rays per packet: 1, 4, 16 or 64 (square tiles of 1, 2, 4 or 8 pixels a side)");
    reg.addEnum("packet.tile_order", cfg.tile_order, def.tile_order,
                {{"scanline", TileOrder::Scanline}, {"morton", TileOrder::Morton}},
                "order in which a pipeline walks its tiles (primary packets)");
    const std::string p = prefix + ".";
    reg.addUInt(p + "rays_per_cycle", cfg.rays_per_cycle, def.rays_per_cycle, 1, 64, "rays/cycle",
                "primary rays generated per cycle");
    reg.addUInt(p + "shade_lanes_per_cycle", cfg.shade_lanes_per_cycle, def.shade_lanes_per_cycle,
                1, 64, "lanes/cycle", "hit lanes entering the shading pipeline per cycle");
    reg.addUInt(p + "shade_latency", cfg.shade_latency, def.shade_latency, 1, 256, "cycles",
                "shading pipeline latency, from a lane's data complete to its results");
    reg.addUInt(p + "packets_in_flight", cfg.packets_in_flight, def.packets_in_flight, 1, 256,
                "packets", "primary packets (with their ray trees) held at once");
    reg.addUInt(p + "requests_in_flight", cfg.requests_in_flight, def.requests_in_flight, 1, 256,
                "requests", "reads outstanding to the shading cache (and texture cache)");
}

}  // namespace rtsim::rgs
