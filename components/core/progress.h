// A progress bar on stderr for anything that runs longer than a few seconds: redrawn in place on a
// terminal, a line every 10 % otherwise (logs, CI).
#pragma once

#include <string>

namespace foresight {

// Progress of one task toward `total` units.
class Progress {
 public:
  Progress(std::string label, double total, bool enabled = true);
  // Sets the units done so far.
  void update(double done);
  // Draws the final state and a newline.
  void finish();

 private:
  std::string label_;
  double total_;
  bool enabled_, tty_, finished_ = false;
  int last_decile_ = -1;
  int last_width_ = -1;
};

}  // namespace foresight
