// A progress bar with percentage and ETA for long work, shown only when stdout is a terminal
// (so that logs and pipes stay clean). Drawn on stderr.
#pragma once

#include <chrono>
#include <string>

namespace rtsim {

/// A one-line note of the stage long work is in ("building kd-tree over 8388608 triangles"),
/// on stderr, only when stdout is a terminal (like the bar).
void stageNote(const std::string& text);

class ProgressBar {
public:
    /// `label` is printed before the bar; `enabled` forces the bar on or off (default: only
    /// when stdout is a terminal).
    explicit ProgressBar(std::string label, int enabled = -1);
    ~ProgressBar();

    /// Redraw for `fraction` in [0, 1] (throttled to ~10 redraws per second).
    void update(double fraction);
    /// Draw 100% and end the line.
    void finish();

private:
    std::string label_;
    bool enabled_;
    bool finished_ = false;
    std::chrono::steady_clock::time_point start_, last_draw_;
    void draw(double fraction);
};

}  // namespace rtsim
