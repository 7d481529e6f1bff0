// Scene lights -> the shading datapath's lights: the one conversion the golden model and the
// chip builder (sim/, which loads the shading unit's light registers) share.
#pragma once

#include "datapath/shading.h"
#include "scene/scene.h"

namespace rtsim {

/// The light as the shading datapath reads it; the direction is normalised (a zero direction
/// becomes (0, 0, -1)).
ShadingLight toShadingLight(const Light& light);

}  // namespace rtsim
