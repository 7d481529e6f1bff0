// The registers the host loads into the chip before a frame: camera, lights, effects and the
// memory image's section addresses, as the shading unit reads them (rgs::ShadingFrame).
#pragma once

#include <string>

#include "datapath/camera.h"
#include "scene/effects.h"
#include "scene/memory_image.h"
#include "scene/scene.h"
#include "shading_unit/shading_unit_config.h"

namespace rtsim {

/// The frame's registers for `scene` seen by `camera` with `effects`, the ray tree bounded by
/// max_depth exactly as the golden model bounds it (max(1, min(max_depth, effects.max_depth))),
/// over `image` (its sections give the addresses). pipeline / pipelines are left for the chip.
/// `intersection_format` is the chip's intersection.format (ShadingFrame::test_format: none for
/// the float datapath).
rgs::ShadingFrame makeShadingFrame(const Scene& scene, const Camera& camera,
                                   const Effects& effects, int max_depth,
                                   const MemoryImage& image,
                                   const std::string& intersection_format = "float");

}  // namespace rtsim
