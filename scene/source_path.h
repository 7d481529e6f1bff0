// How loaders name their input in messages, and where they resolve the files it references.
#pragma once

#include <string>

namespace rtsim {

/// The file name (without directories) used at the start of every loader message.
inline std::string sourceLabel(const std::string& path) {
    size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

/// The directory of `path` with a trailing '/', or "" for a bare file name: prefix it to a
/// relative file name (mtllib, map_Kd, glTF external buffers and images).
inline std::string sourceDirectory(const std::string& path) {
    size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

}  // namespace rtsim
