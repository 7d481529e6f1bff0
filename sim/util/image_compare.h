// Comparing two images: the numbers `rtsim compare` prints and the chip-vs-golden check.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/util/image_io.h"

namespace rtsim {

struct ImageComparison {
    int width = 0, height = 0;
    int channels_compared = 0;     ///< the channels both images have (at most 4)
    double rmse = 0.0;             ///< root mean square difference over compared channels
    double psnr_db = 0.0;          ///< 10 log10(1 / MSE), peak value 1; +inf when identical
    double max_abs_diff = 0.0;     ///< largest |a - b| of any channel
    uint64_t differing_pixels = 0; ///< pixels with some channel |a - b| > tolerance
    double differing_fraction = 0.0;
    bool bit_exact = false;        ///< every compared value identical bit for bit
    double tolerance = 0.0;
    bool matches() const { return differing_pixels == 0; }
    /// Difference map: 8-bit RGB heat map of the per-pixel max |a - b|, scaled to the largest
    /// difference (black = equal; any differing pixel is at least dark red).
    std::vector<uint8_t> diff_map;
};

/// Compare A and B (same size required; throws std::runtime_error otherwise).
ImageComparison compareImages(const LoadedImage& a, const LoadedImage& b, double tolerance);

}  // namespace rtsim
