// Closed test meshes with exactly shared vertices, for the watertightness tests: the builders
// of scene/closed_mesh.h under the tests' namespace.
#pragma once

#include "scene/closed_mesh.h"

namespace rtsim::test {

using rtsim::cubeEdgeTargets;
using rtsim::makeSubdividedCube;

}  // namespace rtsim::test
