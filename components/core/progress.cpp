#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace foresight {

Progress::Progress(std::string label, double total, bool enabled)
    : label_(std::move(label)), total_(total > 0 ? total : 1.0), enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}

void Progress::update(double done) {
  if (!enabled_ || finished_) return;
  const double f = std::clamp(done / total_, 0.0, 1.0);
  if (tty_) {
    constexpr int kWidth = 40;
    const int w = static_cast<int>(f * kWidth);
    if (w == last_width_) return;
    last_width_ = w;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3.0f%%", label_.c_str(), w, "########################################",
                 kWidth - w, "", 100.0 * f);
    std::fflush(stderr);
  } else {
    const int d = static_cast<int>(f * 10);
    if (d == last_decile_) return;
    last_decile_ = d;
    std::fprintf(stderr, "%s: %3d%%\n", label_.c_str(), d * 10);
  }
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  update(total_);
  finished_ = true;
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace foresight
