// The memory a frame needs, estimated before it is allocated, so that a run too large for the
// machine ends in a clear error instead of the kernel's OOM killer (rtsim ... --max-memory).
//
// The estimate adds, to what the process holds already (its resident set after loading the
// scene: libraries, the scene's triangles, materials and textures), the larger of two phases:
//  - the kd-tree build, as the builder states it (kdBuildBytesPerTriangle and
//    kdBuildScratchBytesPerTriangle in scene/kdtree.h): the root's events (up to 6 per
//    triangle, 8 bytes each), the radix sort's buffers (as many again), then the root split's
//    two children (as many again), and each thread's scratch (5 bytes per triangle): 144 + 5 x
//    threads bytes per triangle;
//  - the frame: the tree (8-byte nodes, 4-byte list entries), the memory image (48-byte
//    triangle and 64-byte shading records per triangle, the framebuffer's 16 bytes per pixel)
//    and the host's images (golden and chip RGB, 12 bytes per pixel each, and the files'
//    encoding buffers, 16 per pixel). A golden render never writes the image's framebuffer,
//    whose pages therefore never become resident, and has one RGB image and 4 bytes per pixel
//    of encoding: 16 bytes per pixel in all (cornell 16384 x 16384: 4.3 GB, as measured).
// Before the build the tree is unknown and taken as 3 nodes and 1.5 references per triangle;
// after it, the real counts are used and the check is made again before the memory image.
#pragma once

#include <cstdint>
#include <string>

namespace rtsim {

/// What the frame is for: a golden render only, or the chip beside it (rtsim run, fidelity).
enum class FrameUse { Golden, Chip };

/// The figures of one estimate, in bytes.
struct MemoryEstimate {
    double resident = 0;      ///< held by the process when estimated
    double kd_build = 0;      ///< kd-tree build peak (freed before the frame phase)
    double kd_tree = 0;       ///< the finished tree
    double memory_image = 0;  ///< the chip's memory image (records, tree, framebuffer)
    double host_images = 0;   ///< golden and chip images and their encoding buffers
    /// resident + the larger phase.
    double total() const;
    /// "about 1.21 GiB (held 0.30, kd-tree build 0.22, tree 0.03, memory image 0.14, images 0.05)".
    std::string describe() const;
};

/// The estimate for `triangles` triangles and `pixels` pixels before the tree is built.
MemoryEstimate estimateBeforeBuild(uint64_t triangles, uint64_t pixels, unsigned threads,
                                  FrameUse use);

/// The estimate once the tree is built and held (`nodes`, `references`): the frame phase only.
MemoryEstimate estimateAfterBuild(uint64_t triangles, uint64_t pixels, uint64_t nodes,
                                  uint64_t references, FrameUse use);

/// The machine's available memory (MemAvailable of /proc/meminfo), 0 if unknown.
uint64_t availableMemoryBytes();

/// The process's resident set now (/proc/self/statm), 0 if unknown.
uint64_t residentBytes();

/// "512M", "8G", "1.5GiB", "123456" (bytes): K, M, G, T are powers of 1024, an optional "iB"
/// or "B" after them. Throws std::runtime_error naming `option` and what was expected.
uint64_t parseByteSize(const std::string& text, const std::string& option);

/// Throws std::runtime_error("memory: this run needs about ... but the limit is ...") when the
/// estimate exceeds `limit` (0 = what the process holds plus availableMemoryBytes(); no check
/// when that is unknown).
/// `stage` names what is about to be allocated.
void checkMemoryBudget(const MemoryEstimate& e, uint64_t limit, const std::string& stage);

}  // namespace rtsim
