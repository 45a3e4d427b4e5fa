// The RLS process: binds the RLS component (estimator/estimator_components.h) to topics through the
// driver. Thin: the estimator is estimator/rls.h.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "estimator/commands.h"
#include "config.h"
#include "estimator/estimator_config.h"
#include "driver.h"
#include "estimator/estimator_components.h"

namespace foresight::cmd {

int rls(int argc, char** argv) {
  CLI::App app{
      "RLS parameter estimator process: joint state and torque command in; parameter estimate θ1..θ5 "
      "with covariance out (transient-local)."};
  std::string config_path, name = "rls";
  app.add_option("--config", config_path, "RlsConfig textproto (default: docs/estimators.md)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  CLI11_PARSE(app, argc, argv);

  const auto cfg = load_config(config_path, default_rls());
  estimator::RlsComponent c(name, cfg);
  const int rc = run_component(c, cfg.runtime(), cfg.dds());
  if (c.data().steps == 0 && cfg.skip_in_contact())
    std::fprintf(stderr,
                 "%s: no step processed: skip_in_contact waits for foresight/filtered_wrench (is a force process "
                 "running?)\n",
                 name.c_str());
  std::fprintf(stderr, "%s: %s\n", name.c_str(), c.summary().c_str());
  return rc;
}

}  // namespace foresight::cmd
