// The in-process closed loop (the components on the in-memory bus) and the process pipeline (every
// component its own process over DDS) are one code path: on the thesis scenario they give
// bit-identical commands, and so identical measures.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fixtures/closed_loop.h"
#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;
using foresight::fixtures::sh;
using foresight::fixtures::slurp;

// commands.csv's lines for the in-process commands of steps 0..total-1.
std::string commands_csv(const foresight::fixtures::ClosedLoopResult& r, size_t total) {
  std::string out = "seq,tau1_nm,tau2_nm\n";
  char line[128];
  for (size_t k = 0; k < total && k < r.commands.size(); ++k) {
    std::snprintf(line, sizeof line, "%zu,%a,%a\n", k, r.commands[k][0], r.commands[k][1]);
    out += line;
  }
  return out;
}

void expect_identical(const std::string& controller, bool estimators, int domain) {
  const fs::path d = fs::temp_directory_path() / ("foresight_identity_" + controller + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  std::string log;
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " run --scenario thesis --controller " + controller +
                   (estimators ? "" : " --no-estimators") + " --quiet --no-record --domain " + std::to_string(domain) +
                   " --out " + d.string(),
               &log),
            0)
      << log;
  foresight::fixtures::ClosedLoopOptions o;
  o.controller = foresight::fixtures::controller_config(controller);
  o.use_force_estimator = estimators;
  const auto r = foresight::fixtures::run_closed_loop(o);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const std::string proc = slurp(d / "commands.csv");
  const size_t total = 8000;  // the thesis scenario: 8 s at 1 kHz
  const std::string mem = commands_csv(r, total);
  ASSERT_EQ(std::count(proc.begin(), proc.end(), '\n'), static_cast<long>(total + 1)) << "process run incomplete";
  if (proc != mem) {
    // Name the first step that differs.
    std::istringstream a(proc), b(mem);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb))
      if (la != lb) break;
    FAIL() << controller << ": process and in-process commands differ first at\n  process:    " << la
           << "\n  in-process: " << lb;
  }
  // The measures come from the plant's truth.
  const std::string m = slurp(d / "measures.json");
  EXPECT_NE(m.find("\"source\": \"truth\""), std::string::npos) << m;
  fs::remove_all(d);
}

TEST(InProcessIdentity, EmpiWithEstimatorsGivesTheProcessPipelinesCommandsBitForBit) {
  expect_identical("empi", true, 61);
}

TEST(InProcessIdentity, StiffnessOnTheRawForceGivesTheProcessPipelinesCommandsBitForBit) {
  expect_identical("stiffness", false, 62);
}

}  // namespace
