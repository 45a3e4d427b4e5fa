#include "recorder_config.h"

namespace foresight {

config::RecorderConfig default_recorder() {
  config::RecorderConfig r;
  *r.mutable_runtime() = default_runtime();
  r.mutable_dds();
  r.set_out_file("run.mcap");
  r.set_chunk_period_s(0.25);
  r.set_compression("zstd");
  return r;
}

void validate(const config::RecorderConfig& r, const ConfigSource* src) {
  Checker c(r, src);
  check_runtime(c, "");
  c.positive("chunk_period_s").one_of("compression", {"zstd", "lz4", "none"});
  c.all_finite().throw_if_any();
}

}  // namespace foresight
