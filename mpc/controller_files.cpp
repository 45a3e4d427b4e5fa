#include "controller_files.h"

#include "cli.h"
#include "config.h"
#include "controller_config.h"

namespace foresight::mpc {

config::ControllerConfig load_controller_config(const std::string& path, config::ControllerConfig dflt) {
  auto cfg = load_config(path, std::move(dflt));
  if (!cfg.model().parameter_file().empty()) {
    // Identified parameters (foresight identify) replace θ.
    config::ModelParams mp = cfg.model();
    mp.clear_theta();
    auto src = merge_file(resolve_path(config_dir(path), cfg.model().parameter_file()), &mp);
    if (mp.theta_size() != 5)
      throw ConfigError(src->file() + ": needs 5 values of theta (got " + std::to_string(mp.theta_size()) + ")");
    *cfg.mutable_model()->mutable_theta() = mp.theta();
  }
  return cfg;
}

}  // namespace foresight::mpc
