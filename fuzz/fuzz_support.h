// What the fuzz targets share: inputs that are several files, a private scratch folder, the
// expected-refusal rule and the tiny frame a loaded scene is traced in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rtsim::fuzz {

/// One file of an input.
struct InputFile {
    std::string name;   ///< a plain file name (letters, digits, '.', '_', '-')
    std::string bytes;
};

/// Split an input into files. The input is the main file, named `main_name`, up to the first
/// line "#rtsim-fuzz-file NAME"; each such line starts another file NAME (a glTF's buffers and
/// images, an OBJ's MTL and textures). A NAME that is not a plain file name, or repeats one,
/// ends the input there.
std::vector<InputFile> splitInput(const uint8_t* data, size_t size, const std::string& main_name);

/// Write the files into this process's scratch folder (created once under $TMPDIR and emptied
/// before each input) and return the main file's path.
std::string writeScratch(const std::vector<InputFile>& files);

/// Whether expectAcceptedOrRefused prints each outcome to stderr (the replay program's; off
/// under libFuzzer).
void setReportOutcomes(bool on);

/// Run `parse`; a std::runtime_error with a message is the documented refusal and returns
/// normally. Anything else propagates (an uncaught exception aborts: libFuzzer reports it),
/// and a refusal with an empty message aborts.
void expectAcceptedOrRefused(const std::function<void()>& parse);

/// The scene target's whole path for a scene file: load it (validation included; tessellation
/// level 0) for an 8 x 8 frame, build its kd-tree (no cache) and memory image, render one golden frame, one thread.
void loadAndTraceScene(const std::string& path);

/// A scene target: the input written as `main_name` (split into its files first when
/// `with_files`: a glTF's buffers, an OBJ's MTL) and loaded and traced, accepted or refused.
int fuzzSceneInput(const uint8_t* data, size_t size, const std::string& main_name, bool with_files);

}  // namespace rtsim::fuzz
