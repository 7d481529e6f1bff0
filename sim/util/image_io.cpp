#include "sim/util/image_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <OpenImageIO/imageio.h>

#include "sim/util/output_files.h"

namespace rtsim {

namespace {

/// OpenImageIO's message of a failed write, with the system's reason when it is one of the
/// file system's (its messages say only "File output failed").
std::string writeError(const std::string& path, const std::string& oiio_message) {
    const int err = errno;
    std::string m = path + ": " + oiio_message;
    if (err == ENOSPC || err == EFBIG || err == EDQUOT || err == EROFS || err == EIO)
        m += " (" + std::string(std::strerror(err)) + ")";
    return m;
}

void writeRaw(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc data_type,
              const void* data) {
    produceFileAtomic(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out) throw std::runtime_error(path + ": no image writer: " + OIIO::geterror());
        errno = 0;
        if (!out->open(tmp, spec)) throw std::runtime_error(writeError(path, out->geterror()));
        if (!out->write_image(data_type, data)) throw std::runtime_error(writeError(path, out->geterror()));
        if (!out->close()) throw std::runtime_error(writeError(path, out->geterror()));
    });
}

void checkSize(const std::string& path, int width, int height, size_t n) {
    if (width <= 0 || height <= 0 || size_t(width) * size_t(height) != n)
        throw std::runtime_error(path + ": image size does not match its pixel count");
}

}  // namespace

uint8_t linearToSrgb8(float c) {
    if (!(c > 0.0f)) return 0;  // also NaN
    if (c >= 1.0f) return 255;
    float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return uint8_t(std::lround(std::clamp(s, 0.0f, 1.0f) * 255.0f));
}

void writePng(const std::string& path, int width, int height, const std::vector<glm::vec3>& rgb) {
    checkSize(path, width, height, rgb.size());
    std::vector<uint8_t> bytes(rgb.size() * 3);
    for (size_t i = 0; i < rgb.size(); ++i)
        for (int c = 0; c < 3; ++c) bytes[3 * i + size_t(c)] = linearToSrgb8(rgb[i][c]);
    writePng8(path, width, height, bytes);
}

void writePng8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb8) {
    checkSize(path, width, height, rgb8.size() / 3);
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    writeRaw(path, spec, OIIO::TypeDesc::UINT8, rgb8.data());
}

void writeExr(const std::string& path, int width, int height, const std::vector<glm::vec3>& rgb) {
    checkSize(path, width, height, rgb.size());
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
    spec.attribute("oiio:ColorSpace", "linear");
    spec.attribute("compression", "zip");
    static_assert(sizeof(glm::vec3) == 12, "packed RGB");
    writeRaw(path, spec, OIIO::TypeDesc::FLOAT, rgb.data());
}

void writeAovExr(const std::string& path, int width, int height, const std::vector<float>& z,
                 const std::vector<glm::vec3>& normal, const std::vector<uint32_t>& primid) {
    checkSize(path, width, height, z.size());
    if (normal.size() != z.size() || primid.size() != z.size())
        throw std::runtime_error(path + ": AOV planes differ in size");
    OIIO::ImageSpec spec(width, height, 5, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"Z", "N.x", "N.y", "N.z", "primid"};
    spec.channelformats = {OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::FLOAT,
                           OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::UINT32};
    spec.z_channel = 0;
    spec.attribute("compression", "zip");
    // Native per-channel layout: 4 floats and one uint32 per pixel, 20 bytes.
    std::vector<uint8_t> packed(z.size() * 20);
    for (size_t i = 0; i < z.size(); ++i) {
        float f[4] = {z[i], normal[i].x, normal[i].y, normal[i].z};
        std::memcpy(&packed[20 * i], f, 16);
        std::memcpy(&packed[20 * i + 16], &primid[i], 4);
    }
    writeRaw(path, spec, OIIO::TypeDesc::UNKNOWN, packed.data());
}

LoadedImage readImage(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error(path + ": cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    LoadedImage img;
    img.width = spec.width;
    img.height = spec.height;
    img.channels = spec.nchannels;
    img.channel_names = spec.channelnames;
    img.format = spec.format.c_str();
    img.pixels.resize(size_t(img.width) * size_t(img.height) * size_t(img.channels));
    if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
        throw std::runtime_error(path + ": " + in->geterror());
    in->close();
    return img;
}

}  // namespace rtsim
