// A frame made ready for any fidelity mode: the configured chip, the scene set up (effects,
// kd-tree, memory image), the frame's registers and the caches the chip builds for it; and
// the check of the packet model's every lane against the golden model (tlm and analytic).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "golden/tracer.h"
#include "shading_unit/shading_unit_config.h"
#include "sim/config/chip_config.h"
#include "sim/fidelity/analytic/analytic_model.h"
#include "sim/run/scene_setup.h"

namespace rtsim {

/// Filled in place by prepareFrame (ConfiguredChip must not move).
struct PreparedFrame {
    ConfiguredChip cc;               ///< the chip of --config and --set
    FrameSetup setup;                ///< scene, effects, kd-tree, memory image
    rgs::ShadingFrame frame;         ///< the frame's registers (intersection.format included)
    std::vector<CacheKind> kinds;    ///< the caches the chip builds for it
};

/// Configure the chip (`config`, `sets`), set up `scene` with the ray tree bounded by
/// max_depth and make the frame's registers, as every mode of `rtsim run` does.
/// `two_level`: the mode simulates two-level scenes (the full cycle model); the frame is then
/// two-level when the scene calls for it, --flatten is off and the datapath is float.
void prepareFrame(PreparedFrame& m, const SceneArgs& scene, const std::string& config,
                  const std::vector<std::string>& sets, int max_depth, bool two_level = false);

/// Lanes compared with the golden model by a hit check.
struct HitCheck {
    uint64_t lanes = 0;      ///< lanes checked
    uint64_t differing = 0;  ///< lanes whose hit (or, for shadow rays, occlusion) differs
    double seconds = 0;      ///< time spent checking, summed over the model's threads
};

/// Install on `model` an observer comparing every lane's result with `tracer` (closest hit: the
/// same t and primitive; shadow rays: occlusion), counted in `check`; both must outlive the
/// model's run. Safe with a model of several threads (the counts are kept under a lock).
void checkHitsAgainstGolden(fidelity::PacketModel& model, const GoldenTracer& tracer,
                            HitCheck& check);

}  // namespace rtsim
