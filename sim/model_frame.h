// A frame made ready for the packet model (sim/fidelity_analytic.h) of the tlm and analytic
// modes and their tests: the configured chip, the prepared scene, the frame's registers and
// the caches the chip builds; and the check of every lane's hit against the golden model.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "golden/tracer.h"
#include "shading_unit/shading_unit_config.h"
#include "sim/chip_config.h"
#include "sim/fidelity_analytic.h"
#include "sim/scene_setup.h"

namespace rtsim {

/// Filled in place by prepareModelFrame (ConfiguredChip must not move).
struct ModelFrame {
    ConfiguredChip cc;               ///< the chip of --config and --set
    FrameSetup setup;                ///< scene, effects, kd-tree, memory image
    rgs::ShadingFrame frame;         ///< the frame's registers (intersection.format included)
    std::vector<CacheKind> kinds;    ///< the caches the chip builds for it
};

/// Configure the chip (`config`, `sets`), set up `scene` with the ray tree bounded by
/// max_depth and make the frame's registers, as `rtsim run` does.
void prepareModelFrame(ModelFrame& m, const SceneArgs& scene, const std::string& config,
                       const std::vector<std::string>& sets, int max_depth);

/// Lanes compared with the golden model by a hit check.
struct HitCheck {
    uint64_t lanes = 0;      ///< lanes checked
    uint64_t differing = 0;  ///< lanes whose hit (or, for shadow rays, occlusion) differs
    double seconds = 0;      ///< wall time spent checking
};

/// Install on `model` an observer comparing every lane's result with `tracer` (closest hit: the
/// same t and primitive; shadow rays: occlusion), counted in `check`; both must outlive the
/// model's run.
void checkHitsAgainstGolden(analytic::PacketModel& model, const GoldenTracer& tracer,
                            HitCheck& check);

}  // namespace rtsim
