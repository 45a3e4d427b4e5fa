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

ComponentParts make_rls(const std::string& config_path, const std::string& name) {
  const auto cfg = load_config(config_path, default_rls());
  auto c = std::make_unique<estimator::RlsComponent>(name, cfg);
  estimator::RlsComponent* r = c.get();
  ComponentParts p;
  p.runtime = cfg.runtime();
  p.dds = cfg.dds();
  p.after = [r, name, skip = cfg.skip_in_contact()] {
    if (r->data().steps == 0 && skip)
      std::fprintf(stderr,
                   "%s: no step processed: skip_in_contact waits for foresight/filtered_wrench (is a force process "
                   "running?)\n",
                   name.c_str());
    std::fprintf(stderr, "%s: %s\n", name.c_str(), r->summary().c_str());
  };
  p.component = std::move(c);
  return p;
}

int rls(int argc, char** argv) {
  CLI::App app{
      "RLS parameter estimator process: joint state and torque command in; parameter estimate θ1..θ5 "
      "with covariance out (transient-local)."};
  std::string config_path, name = "rls";
  app.add_option("--config", config_path, "RlsConfig textproto (default: docs/estimators.md)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  CLI11_PARSE(app, argc, argv);
  ComponentParts p = make_rls(config_path, name);
  const int rc = run_component(*p.component, p.runtime, p.dds);
  p.after();
  return rc;
}

}  // namespace foresight::cmd
