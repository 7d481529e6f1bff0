#include "sim/util/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace rtsim {

namespace {

/// Heat colour for t in [0, 1]: black -> red -> yellow -> white.
void heat(double t, uint8_t* rgb) {
    t = std::clamp(t, 0.0, 1.0);
    double r = std::clamp(3.0 * t, 0.0, 1.0), g = std::clamp(3.0 * t - 1.0, 0.0, 1.0),
           b = std::clamp(3.0 * t - 2.0, 0.0, 1.0);
    rgb[0] = uint8_t(std::lround(r * 255.0));
    rgb[1] = uint8_t(std::lround(g * 255.0));
    rgb[2] = uint8_t(std::lround(b * 255.0));
}

}  // namespace

ImageComparison compareImages(const LoadedImage& a, const LoadedImage& b, double tolerance) {
    if (a.width != b.width || a.height != b.height)
        throw std::runtime_error("images differ in size: " + std::to_string(a.width) + "x" +
                                 std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                                 std::to_string(b.height));
    ImageComparison c;
    c.width = a.width;
    c.height = a.height;
    c.tolerance = tolerance;
    c.channels_compared = std::min({a.channels, b.channels, 4});
    const size_t n = size_t(a.width) * size_t(a.height);
    std::vector<double> pixel_diff(n, 0.0);
    double sum_sq = 0.0;
    bool exact = true;
    for (size_t i = 0; i < n; ++i) {
        bool differs = false;
        for (int ch = 0; ch < c.channels_compared; ++ch) {
            float va = a.pixels[i * size_t(a.channels) + size_t(ch)];
            float vb = b.pixels[i * size_t(b.channels) + size_t(ch)];
            if (std::memcmp(&va, &vb, sizeof(float)) != 0) exact = false;
            double d;
            if (std::isinf(va) && std::isinf(vb) && (va > 0) == (vb > 0))
                d = 0.0;  // equal infinities (a Z AOV miss)
            else if (std::isnan(va) || std::isnan(vb))
                d = (std::isnan(va) && std::isnan(vb)) ? 0.0 : std::numeric_limits<double>::infinity();
            else
                d = std::fabs(double(va) - double(vb));
            if (std::isfinite(d)) sum_sq += d * d;
            pixel_diff[i] = std::max(pixel_diff[i], d);
            if (d > tolerance) differs = true;
        }
        c.max_abs_diff = std::max(c.max_abs_diff, pixel_diff[i]);
        if (differs) ++c.differing_pixels;
    }
    c.bit_exact = exact;
    double mse = n && c.channels_compared ? sum_sq / double(n * size_t(c.channels_compared)) : 0.0;
    c.rmse = std::sqrt(mse);
    c.psnr_db = mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
    c.differing_fraction = n ? double(c.differing_pixels) / double(n) : 0.0;
    c.diff_map.assign(n * 3, 0);
    double scale = std::isfinite(c.max_abs_diff) && c.max_abs_diff > 0.0 ? c.max_abs_diff : 1.0;
    for (size_t i = 0; i < n; ++i) {
        if (pixel_diff[i] <= 0.0) continue;
        double t = std::isfinite(pixel_diff[i]) ? pixel_diff[i] / scale : 1.0;
        heat(std::max(t, 0.15), &c.diff_map[3 * i]);
    }
    return c;
}

}  // namespace rtsim
