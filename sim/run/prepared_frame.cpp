// A frame made ready for any mode, and the hit check (contract in prepared_frame.h).
#include "sim/run/prepared_frame.h"

#include <chrono>
#include <memory>
#include <mutex>

#include "sim/config/chip_frame.h"

namespace rtsim {

void prepareFrame(PreparedFrame& m, const SceneArgs& scene, const std::string& config,
                  const std::vector<std::string>& sets, int max_depth, bool two_level) {
    configureChip(m.cc, config, sets);
    const ChipConfig& cfg = m.cc.chip;
    // Number formats are studied on the flattened scene (the two-level tracer is float only).
    const bool float_datapath =
        cfg.traversal.format == "float" && cfg.intersection.format == "float";
    m.setup = setupFrame(scene, max_depth, cfg.intersection.test, FrameUse::Chip,
                         two_level && float_datapath);
    const PreparedScene& p = m.setup.prepared;
    m.frame = makeShadingFrame(p.scene, p.camera, m.setup.effects, max_depth, m.setup.image,
                               cfg.intersection.format);
    m.kinds = analytic::builtCacheKinds(m.frame);
}

void checkHitsAgainstGolden(fidelity::PacketModel& model, const GoldenTracer& tracer,
                            HitCheck& check) {
    auto tally = std::make_shared<std::mutex>();  // the model's threads check at once
    model.setHitObserver([&tracer, &check, tally](const rtl::RayPacket& pk,
                                                  const rtl::PacketResult& r) {
        const auto t0 = std::chrono::steady_clock::now();
        uint64_t lanes = 0, differing = 0;
        // The golden model's packet queries, a group of kPacketLanes consecutive lanes at a
        // time (a row of a tile: coherent rays), each lane's answer bit for bit its single-ray
        // query's (GoldenTracer::intersectPacket).
        constexpr int kGroup = GoldenTracer::kPacketLanes;
        for (int l0 = 0; l0 < rtl::kMaxPacketLanes; l0 += kGroup) {
            const uint32_t group = uint32_t(pk.lane_mask >> l0) & ((1u << kGroup) - 1u);
            if (!group) continue;
            Hit golden[kGroup];
            bool occluded[kGroup];
            if (pk.kind == rtl::RayKind::Shadow)
                tracer.occludedPacket(&pk.rays[size_t(l0)], group, occluded);
            else
                tracer.intersectPacket(&pk.rays[size_t(l0)], group, golden);
            for (uint32_t m = group; m; m &= m - 1) {
                const int k = __builtin_ctz(m);
                const size_t l = size_t(l0 + k);
                const bool hit = (r.hit_mask >> l) & 1u;
                const Hit& g = golden[k];
                const bool same =
                    pk.kind == rtl::RayKind::Shadow
                        ? occluded[k] == hit
                        : g.valid() == hit &&
                              (!hit || (g.t == r.hits[l].t && g.prim == r.hits[l].prim));
                ++lanes;
                differing += same ? 0 : 1;
            }
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard<std::mutex> lock(*tally);
        check.lanes += lanes;
        check.differing += differing;
        check.seconds += seconds;
    });
}

}  // namespace rtsim
