// A seeded generator of valid chip configurations (`rtsim config --random SEED`, the soak test
// LongSoak.*): every key of the registry drawn within its declared range and rule, the draw
// repeated until the cross-key rules (ChipConfig::validate) accept it and the memory interface
// has requesters enough for any frame (checkMemoryRequesters with every cache kind).
//
// Each key keeps its default with probability 1/2; otherwise a Bool is a coin, an Enum one of
// its names, an Int or Float log-uniform within its range narrowed to [default / 16,
// default x 16] (uniform over the range where the default is 0 or the range holds negative
// values), an Int with a rule redrawn until the rule accepts it. The narrowing keeps a random
// chip within a factor of 16 of a real one per key, so a tiny frame stays a tiny simulation.
// traversal.stack_depth is drawn only at or above its default: a stack shallower than the
// kd-tree is deep stops a run by design, which is not what the soak looks for.
// String keys (the datapath formats) keep their defaults: tests/cli/chip_formats_test.cpp
// covers them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rtsim {

/// The configuration of `seed` as `--set KEY=VALUE` strings, applied over `base` (a preset or
/// file, "" for the built-in defaults); the same seed and base always give the same strings.
/// Throws rtl::ConfigError if 10,000 draws all break a cross-key rule.
std::vector<std::string> randomConfigSets(uint64_t seed, const std::string& base);

}  // namespace rtsim
