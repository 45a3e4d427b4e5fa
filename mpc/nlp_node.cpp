// The NLP process: beside the loop, every nlp.solve_period_s of the run's clock (the JointState
// stamps: sim time in lockstep), solves the full-horizon NLP of eq 5.34-5.36 (mpc/nlp.h) from the
// latest state and reference and publishes the solution. It only reads the loop's topics, through
// best-effort keep-last-1 readers, so a slow solve never holds the lockstep loop back, and it never
// publishes a torque command. Thin: the problem and the solver are in mpc/nlp.cpp.
#include <CLI/CLI.hpp>

#include "mpc/commands.h"
#include "config.h"
#include "controller_config.h"
#include "controller_files.h"
#include "driver.h"
#include "foresight_bounds.h"  // the NlpSolution's bound, read from the IDL
#include "nlp_component.h"

namespace foresight::cmd {

int nlp(int argc, char** argv) {
  CLI::App app{"Full-horizon NLP (eq 5.34-5.36, Ipopt) out of the loop: joint state, reference and force in; "
               "NlpSolution out every nlp.solve_period_s. Never commands the arm."};
  std::string config_path, name = "nlp";
  bool verbose = false;
  app.add_option("--config", config_path, "ControllerConfig textproto; its nlp block, model and model_environment are used "
                                          "(default: the empi configuration's)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  app.add_flag("--verbose", verbose, "Ipopt's own iteration log on stdout (print_level 5)");
  CLI11_PARSE(app, argc, argv);

  auto cfg = mpc::load_controller_config(config_path, default_controller("empi"));
  mpc::NlpModel model = mpc::nlp_model(cfg);
  if (model.steps > static_cast<int>(kNlpSolutionMax))
    throw ConfigError((config_path.empty() ? std::string("nlp") : config_path) + ": nlp.horizon_s / nlp.step_s = " +
                      std::to_string(model.steps) + " steps, more than the " +
                      std::to_string(kNlpSolutionMax) + " NlpSolution carries");
  if (verbose) model.print_level = 5;
  mpc::NlpComponent c(name, cfg, model);
  return run_component(c, cfg.runtime(), cfg.dds());
}

}  // namespace foresight::cmd
