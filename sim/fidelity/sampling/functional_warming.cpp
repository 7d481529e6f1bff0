// Functional warming (contract in functional_warming.h).
#include "sim/fidelity/sampling/functional_warming.h"

#include <algorithm>
#include <map>

#include "sim/fidelity/packet_model.h"

namespace rtsim {

CacheWarming functionalWarming(const SamplePlan& plan, uint32_t warm_tiles, const ChipConfig& cfg,
                               const MemoryImage& image, const rgs::ShadingFrame& frame,
                               const std::vector<CacheKind>& kinds, unsigned threads) {
    CacheWarming out;
    if (warm_tiles == 0 || plan.positions.empty()) return out;
    std::vector<char> rendered(plan.frame_tiles, 0);
    for (uint32_t t : plan.positions) rendered[t] = 1;
    // Each segment's warm tiles: the skipped positions just before its first.
    std::vector<std::pair<uint32_t, std::vector<uint32_t>>> segments;  // start index, tiles
    std::vector<uint32_t> warm;
    for (uint32_t j = 0; j < plan.positions.size(); ++j) {
        const uint32_t t0 = plan.positions[j];
        if (j > 0 && plan.positions[j - 1] + 1 == t0) continue;
        // Only the gap since the previous segment: the tiles before it already warmed the
        // caches before that segment ran, and warming them again would put their lines above
        // that segment's own.
        const uint32_t gap_start = j > 0 ? plan.positions[j - 1] + 1 : 0;
        const uint32_t from = t0 - std::min(warm_tiles, t0 - gap_start);
        std::vector<uint32_t> tiles;
        for (uint32_t t = from; t < t0; ++t)
            if (!rendered[t]) tiles.push_back(t);
        if (tiles.empty()) continue;
        warm.insert(warm.end(), tiles.begin(), tiles.end());
        segments.emplace_back(j, std::move(tiles));
    }
    if (warm.empty()) return out;
    std::sort(warm.begin(), warm.end());
    warm.erase(std::unique(warm.begin(), warm.end()), warm.end());

    // Walk the warm tiles: their reads by tile, in the order the units would make them.
    std::vector<bool> built(kCacheKinds, false);
    for (CacheKind k : kinds) built[size_t(k)] = true;
    rgs::ShadingFrame f = frame;
    f.sample_positions = warm;
    fidelity::PacketModel model(cfg, image, f, threads);
    const uint32_t P = model.pipelines();
    const bool shared = cfg.cache_sharing == CacheSharing::Shared;
    std::map<uint32_t, std::vector<WarmAccess>> by_tile;
    fidelity::PacketWork w;
    for (uint32_t p = 0; p < P; ++p)
        while (model.next(p, w)) {
            const uint32_t t = warm[size_t(w.tree) * P + p];
            std::vector<WarmAccess>& acc = by_tile[t];
            for (const fidelity::CacheAccess& a : w.accesses)
                if (built[size_t(a.kind)])
                    acc.push_back({shared ? 0u : t % cfg.pipelines, a.kind, a.addr});
        }
    for (auto& [start, tiles] : segments) {
        WarmGroup g;
        g.start_index = start;
        std::map<std::pair<uint32_t, int>, uint64_t> last;  // (pipeline, kind) -> last line
        for (uint32_t t : tiles)
            for (const WarmAccess& a : by_tile[t]) {
                const uint64_t l = a.addr / cfg.cache(a.kind).line_bytes;
                auto [it, fresh] = last.try_emplace({a.pipeline, int(a.kind)}, l);
                if (!fresh && it->second == l) continue;
                it->second = l;
                g.accesses.push_back(a);
            }
        out.push_back(std::move(g));
    }
    return out;
}

}  // namespace rtsim
