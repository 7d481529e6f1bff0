// ShadingUnitConfig: the declaration of its keys to the parameter registry (type, default, unit,
// range, description) and the checks of the fields the builder copies.
#include <string>

#include "rtl_model/params.h"
#include "shading_unit/shading_unit_config.h"

namespace rtsim::rgs {

void ShadingUnitConfig::validate(const std::string& prefix) const {
    // The keys (packet.*, rays_per_cycle, ...) are checked by the registry; here only the
    // fields the builder copies.
    rtl::checkLineBytesField(prefix, "shading_line_bytes", shading_line_bytes);
    rtl::checkLineBytesField(prefix, "texture_line_bytes", texture_line_bytes);
    rtl::checkLineBytesField(prefix, "framebuffer_write_bytes", framebuffer_write_bytes);
}

void ShadingUnitConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                      ShadingUnitConfig& cfg) {
    const ShadingUnitConfig def;
    reg.addUInt("packet.rays", cfg.packet_rays, def.packet_rays, 1, 64, "rays",
                "rays per packet: 1, 4, 16 or 64 (square tiles of 1, 2, 4 or 8 pixels a side)",
                rtl::oneOf({1, 4, 16, 64}));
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
