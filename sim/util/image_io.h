// Image files through OpenImageIO: the rendered image (PNG, EXR), the AOVs (EXR), and
// reading any image back for comparison.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace rtsim {

/// Linear radiance -> 8-bit sRGB (clamped), the value written to PNG files.
uint8_t linearToSrgb8(float linear);

/// Write linear RGB as an 8-bit sRGB PNG (atomically).
void writePng(const std::string& path, int width, int height, const std::vector<glm::vec3>& rgb);
/// Write linear RGB as a 32-bit float OpenEXR (atomically; bit-exact floats).
void writeExr(const std::string& path, int width, int height, const std::vector<glm::vec3>& rgb);
/// Write an 8-bit RGB PNG from already-encoded bytes (used for difference maps).
void writePng8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb8);

/// Write the AOV EXR: channels `Z` (float: hit distance along the normalised primary ray,
/// +inf on a miss), `N.x N.y N.z` (float: geometric normal) and `primid` (32-bit unsigned
/// integer channel, EXR pixel type UINT: triangle index, 0xFFFFFFFF on a miss).
void writeAovExr(const std::string& path, int width, int height, const std::vector<float>& z,
                 const std::vector<glm::vec3>& normal, const std::vector<uint32_t>& primid);

/// An image read back as 32-bit floats, channels interleaved.
struct LoadedImage {
    int width = 0, height = 0, channels = 0;
    std::vector<std::string> channel_names;
    std::vector<float> pixels;  ///< width * height * channels
    std::string format;         ///< the file's pixel type, e.g. "uint8", "float"
};

/// Read any image OpenImageIO understands; throws std::runtime_error naming the file.
LoadedImage readImage(const std::string& path);

}  // namespace rtsim
