// JSON forms of the records every report contains (one schema across commands).
#pragma once

#include <nlohmann/json.hpp>

#include "datapath/camera.h"
#include "golden/tracer.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/memory_image.h"
#include "scene/scene.h"

namespace rtsim {

nlohmann::json toJson(const Camera& c);
nlohmann::json toJson(const Effects& e);
nlohmann::json toJson(const KdBuildStats& s);
nlohmann::json toJson(const LoadStats& s);
nlohmann::json toJson(const RayCounts& r);
/// Steps, leaves and tests; in a two-level trace also the top-level steps and leaves and the
/// instances entered (keys present only when any is non-zero).
nlohmann::json toJson(const TraceCounters& t);
/// The two-level form: each object (triangles stored once, instances of it, tree nodes), the
/// instance counts, the triangles stored against the flattened count, the top-level tree's
/// statistics and the build time.
nlohmann::json toJson(const Scene& scene, const InstancedTree& instanced);
/// Sections of the memory image: name, base address, bytes, record size; plus the total.
nlohmann::json toJson(const MemoryImage& image);
/// Counts, bounds, materials, lights and warnings of a scene (`rtsim scene-info --json`).
nlohmann::json sceneSummaryJson(const Scene& scene);

}  // namespace rtsim
