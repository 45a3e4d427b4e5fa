// The recorder's configuration beside it: default and checks of RecorderConfig. (Moves with the
// recording code to recording/.)
#pragma once

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The full default of the recorder (run.mcap, 0.25 s chunks, zstd).
config::RecorderConfig default_recorder();

// Checks a recorder configuration; throws ConfigError with every problem found.
void validate(const config::RecorderConfig& c, const ConfigSource* src);

}  // namespace foresight
