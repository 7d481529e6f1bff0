// Texture sampling shared by the golden model and the shading unit: bilinear filtering with
// repeat wrapping of RGBA8 texels whose colour is sRGB-encoded (glTF / PNG convention),
// filtered after conversion to linear. Texels are read through a fetch callback so that the
// chip can route every texel read through its shading cache.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace rtsim {

/// sRGB-encoded 8-bit value -> linear [0, 1] (IEC 61966-2-1), as a 256-entry table: the
/// chip's lookup ROM.
inline const std::array<float, 256>& srgbToLinearTable() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) {
            double c = i / 255.0;
            t[i] = float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
        }
        return t;
    }();
    return table;
}

/// One texel in linear RGB with linear alpha.
inline glm::vec4 decodeTexel(const std::array<uint8_t, 4>& t) {
    const auto& lut = srgbToLinearTable();
    return glm::vec4(lut[t[0]], lut[t[1]], lut[t[2]], float(t[3]) * (1.0f / 255.0f));
}

/// Bilinear sample at texture coordinates (u, v) of a width x height texture. (0, 0) is the
/// top-left corner of the top-left texel (texel rows top first, glTF's convention; loaders of
/// bottom-up formats flip v); texel centres are at ((i + 0.5) / width, (j + 0.5) / height).
/// Coordinates wrap (repeat); non-finite coordinates sample at 0. `fetch(x, y)` returns the
/// RGBA8 texel at column x, row y (both in range) as std::array<uint8_t, 4>.
template <class Fetch>
glm::vec4 sampleBilinear(int width, int height, glm::vec2 uv, Fetch&& fetch) {
    if (width <= 0 || height <= 0) return glm::vec4(1.0f);
    auto wrap01 = [](float c) {
        if (!std::isfinite(c)) return 0.0f;
        float f = c - std::floor(c);
        return f < 1.0f ? f : 0.0f;  // c - floor(c) can round up to 1 for tiny negative c
    };
    float x = wrap01(uv.x) * float(width) - 0.5f;
    float y = wrap01(uv.y) * float(height) - 0.5f;
    float fx0 = std::floor(x), fy0 = std::floor(y);
    float wx = x - fx0, wy = y - fy0;
    auto wrapIndex = [](int i, int n) { return ((i % n) + n) % n; };
    int x0 = wrapIndex(int(fx0), width), x1 = wrapIndex(int(fx0) + 1, width);
    int y0 = wrapIndex(int(fy0), height), y1 = wrapIndex(int(fy0) + 1, height);
    glm::vec4 t00 = decodeTexel(fetch(x0, y0)), t10 = decodeTexel(fetch(x1, y0));
    glm::vec4 t01 = decodeTexel(fetch(x0, y1)), t11 = decodeTexel(fetch(x1, y1));
    glm::vec4 top = t00 + wx * (t10 - t00);
    glm::vec4 bottom = t01 + wx * (t11 - t01);
    return top + wy * (bottom - top);
}

}  // namespace rtsim
