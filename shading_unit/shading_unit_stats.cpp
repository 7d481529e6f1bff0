// The shading unit's statistics (contract in shading_unit_stats.h).
#include "shading_unit/shading_unit_stats.h"

namespace rtsim::rgs {

void registerShadingUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                              const ShadingUnitStats& s) {
    const std::string p = prefix + ".";
    for (int k = 0; k < rtl::kRayKinds; ++k) {
        const std::string kind = rtl::rayKindName(rtl::RayKind(k));
        reg.addCounter(p + "packets." + kind, &s.packets[size_t(k)], "packets",
                       kind + " packets sent to traversal");
        reg.addCounter(p + "rays." + kind, &s.rays[size_t(k)], "rays",
                       kind + " rays sent to traversal");
    }
    reg.addCounter(p + "results", &s.results, "packets", "packet results taken");
    reg.addCounter(p + "lanes_shaded", &s.lanes_shaded, "lanes",
                   "hit lanes shaded (closest-hit packets)");
    reg.addCounter(p + "pixels", &s.pixels, "pixels",
                   "pixels written to the framebuffer and acknowledged");
    reg.addCounter(p + "framebuffer_bytes", &s.framebuffer_bytes, "bytes",
                   "bytes written to the framebuffer");
    reg.addCounter(p + "shading_requests", &s.shading_requests, "requests",
                   "reads sent to the shading cache");
    reg.addCounter(p + "shading_bytes_requested", &s.shading_bytes_requested, "bytes",
                   "bytes requested from the shading cache");
    reg.addCounter(p + "texture_requests", &s.texture_requests, "requests",
                   "reads sent to the texture cache");
    reg.addCounter(p + "texture_bytes_requested", &s.texture_bytes_requested, "bytes",
                   "bytes requested from the texture cache");
    reg.addCounter(p + "max_trees_in_flight", &s.max_trees_in_flight, "packets",
                   "most primary packets (ray trees) held at once", true);
    rtl::registerActivity(reg, p, s, "generated rays, shaded lanes, or sent a packet or a write");
}

}  // namespace rtsim::rgs
