// The shading unit's statistics: the counters the unit keeps and their one declaration (names,
// units, descriptions), used by the unit itself and by every fidelity mode, which fills the same
// counters from its own model (sim/fidelity/). SystemC-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"
#include "rtl_model/unit_activity.h"

namespace rtsim::rgs {

/// The unit's counters; every one is declared by registerShadingUnitStats.
struct ShadingUnitStats : rtl::UnitActivity {
    std::array<uint64_t, rtl::kRayKinds> packets{};  ///< packets sent, by rtl::RayKind
    std::array<uint64_t, rtl::kRayKinds> rays{};     ///< rays sent, by rtl::RayKind
    uint64_t results = 0;                            ///< packet results taken
    uint64_t lanes_shaded = 0;                       ///< hit lanes shaded (closest-hit packets)
    uint64_t pixels = 0;                             ///< pixels written to the framebuffer
    uint64_t framebuffer_bytes = 0;                  ///< bytes written to the framebuffer
    uint64_t shading_requests = 0;                   ///< reads sent to the shading cache
    uint64_t shading_bytes_requested = 0;            ///< bytes requested from the shading cache
    uint64_t texture_requests = 0;                   ///< reads sent to the texture cache
    uint64_t texture_bytes_requested = 0;            ///< bytes requested from the texture cache
    uint64_t max_trees_in_flight = 0;  ///< most primary packets (ray trees) held at once

    /// Add `o` (sums over packets or pipelines; max_trees_in_flight: the larger).
    ShadingUnitStats& operator+=(const ShadingUnitStats& o) {
        rtl::UnitActivity::operator+=(o);
        for (size_t k = 0; k < packets.size(); ++k) packets[k] += o.packets[k];
        for (size_t k = 0; k < rays.size(); ++k) rays[k] += o.rays[k];
        results += o.results;
        lanes_shaded += o.lanes_shaded;
        pixels += o.pixels;
        framebuffer_bytes += o.framebuffer_bytes;
        shading_requests += o.shading_requests;
        shading_bytes_requested += o.shading_bytes_requested;
        texture_requests += o.texture_requests;
        texture_bytes_requested += o.texture_bytes_requested;
        if (o.max_trees_in_flight > max_trees_in_flight)
            max_trees_in_flight = o.max_trees_in_flight;
        return *this;
    }
};

/// Register `s` under `prefix` (e.g. "pipeline0.rgs"); the counters must outlive the
/// registry's use. The activity counters (rtl::registerActivity) and the figures derived from
/// them are clocked: a registration with rtl::Measured::Unclocked declares them unmeasured.
void registerShadingUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                              const ShadingUnitStats& s);

}  // namespace rtsim::rgs
