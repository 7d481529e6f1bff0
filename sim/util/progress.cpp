#include "sim/util/progress.h"

#include <algorithm>
#include <cstdio>

#include <unistd.h>

namespace rtsim {

void stageNote(const std::string& text) {
    if (isatty(STDOUT_FILENO)) std::fprintf(stderr, "%s\n", text.c_str());
}

ProgressBar::ProgressBar(std::string label, int enabled)
    : label_(std::move(label)),
      enabled_(enabled < 0 ? isatty(STDOUT_FILENO) != 0 : enabled != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() {
    if (enabled_ && !finished_) std::fprintf(stderr, "\n");
}

void ProgressBar::update(double fraction) {
    if (!enabled_) return;
    auto now = std::chrono::steady_clock::now();
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw(fraction);
}

void ProgressBar::finish() {
    if (!enabled_ || finished_) return;
    draw(1.0);
    std::fprintf(stderr, "\n");
    finished_ = true;
}

void ProgressBar::draw(double fraction) {
    fraction = std::clamp(fraction, 0.0, 1.0);
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    constexpr int kWidth = 30;
    int filled = int(fraction * kWidth + 0.5);
    std::string bar(size_t(filled), '#');
    bar.append(size_t(kWidth - filled), '.');
    if (fraction > 0.0 && fraction < 1.0) {
        double eta = elapsed * (1.0 - fraction) / fraction;
        std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.1fs elapsed, ETA %.1fs   ", label_.c_str(),
                     bar.c_str(), 100.0 * fraction, elapsed, eta);
    } else {
        std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.1fs elapsed              ", label_.c_str(),
                     bar.c_str(), 100.0 * fraction, elapsed);
    }
    std::fflush(stderr);
}

}  // namespace rtsim
