// Writing result files so that no half-written file ever looks complete: everything is
// written to a temporary name in the same directory and renamed into place.
#pragma once

#include <functional>
#include <string>

namespace rtsim {

/// Create DIR (and parents); throws std::runtime_error naming DIR on failure.
void ensureDirectory(const std::string& dir);

/// Write `contents` to PATH atomically (temporary file + rename).
void writeFileAtomic(const std::string& path, const std::string& contents);

/// Call write(tmp_path) to produce the file under a temporary name, then rename it to PATH.
/// The temporary keeps PATH's extension so that format-sniffing writers (OpenImageIO) work.
/// If write throws, the temporary is removed and the exception propagates.
void produceFileAtomic(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace rtsim
