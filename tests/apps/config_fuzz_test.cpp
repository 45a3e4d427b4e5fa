// The randomized configuration fuzz of issue 25: for every configuration kind, hundreds of
// mutations of its full default (a fixed seed: the same cases every run), each refused with
// file:line:col or accepted by the kind's checks; a sample of the accepted plant, controller,
// force estimator, planner and scenario files runs the in-process closed loop (the components the
// processes run) and every command and state stays finite.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "component_kinds.h"
#include "config.h"
#include "fixtures/closed_loop.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"

namespace foresight {
namespace {

namespace fs = std::filesystem;

constexpr int kMutationsPerKind = 220;
constexpr int kRunsPerKind = 12;         // accepted files run in the closed loop, per runnable kind
constexpr double kRunDurationS = 0.25;   // of the thesis scenario (its start: the free approach)

fs::path scratch_dir() {
  const fs::path d = fs::temp_directory_path() / ("foresight_fuzz_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

std::vector<std::string> lines_of(const std::string& t) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < t.size()) {
    const size_t nl = t.find('\n', at);
    out.push_back(t.substr(at, nl == std::string::npos ? std::string::npos : nl - at));
    at = nl == std::string::npos ? t.size() : nl + 1;
  }
  return out;
}

std::string join(const std::vector<std::string>& ls) {
  std::string t;
  for (const auto& l : ls) t += l + "\n";
  return t;
}

// One edit of a printed configuration (every field on its own line): a number made hostile or
// scaled, an enum given a number or a name it does not have, a bool flipped, a string replaced, a
// field given twice, a line dropped, an unknown field added, or a character damaged.
std::string mutate(const std::string& text, std::mt19937_64& rng) {
  static const std::vector<std::string> kHostile = {"nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-300", "0", "-1",
                                                    "4294967296", "-2147483649", "18446744073709551616", "0x7f", "1e400"};
  static const std::vector<double> kScale = {-1.0, 0.0, 1e-6, 1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, 1e6};
  std::vector<std::string> ls = lines_of(text);
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % std::max<size_t>(n, 1)); };
  // Lines "name: value" and where their values start.
  std::vector<size_t> scalars;
  for (size_t i = 0; i < ls.size(); ++i)
    if (ls[i].find(": ") != std::string::npos) scalars.push_back(i);
  const int op = static_cast<int>(rng() % 100);
  if (scalars.empty() || op >= 90) {  // a character deleted or replaced anywhere
    std::string t = join(ls);
    if (t.empty()) return t;
    const size_t at = pick(t.size());
    if (rng() % 2) t.erase(at, 1);
    else t[at] = "{}[]:,\"x0-.#"[pick(12)];
    return t;
  }
  const size_t li = scalars[pick(scalars.size())];
  std::string& l = ls[li];
  const size_t colon = l.find(": ");
  const std::string name = l.substr(0, colon), value = l.substr(colon + 2);
  const bool number = !value.empty() && (std::isdigit(static_cast<unsigned char>(value[0])) || value[0] == '-' || value[0] == '[');
  const bool boolean = value == "true" || value == "false";
  const bool str = !value.empty() && value[0] == '"';
  if (op < 50 && number) {  // a number (or one element of a list) hostile or scaled
    std::vector<std::pair<size_t, size_t>> nums;  // [begin, end) of each number in the value
    for (size_t i = 0; i < value.size();) {
      if (std::isdigit(static_cast<unsigned char>(value[i])) || value[i] == '-' || value[i] == '.') {
        size_t j = i;
        while (j < value.size() && value[j] != ',' && value[j] != ']' && value[j] != ' ') ++j;
        nums.emplace_back(i, j);
        i = j;
      } else {
        ++i;
      }
    }
    if (!nums.empty()) {
      const auto [b, e] = nums[pick(nums.size())];
      std::string v;
      if (rng() % 2) {
        v = kHostile[pick(kHostile.size())];
      } else {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", std::strtod(value.substr(b, e - b).c_str(), nullptr) * kScale[pick(kScale.size())]);
        v = buf;
      }
      l = name + ": " + value.substr(0, b) + v + value.substr(e);
    }
  } else if (op < 58 && !number && !boolean && !str) {  // an enum: a number or a name it lacks
    l = name + ": " + (rng() % 2 ? std::to_string(pick(40)) : std::string("NO_SUCH_VALUE"));
  } else if (op < 64 && boolean) {
    l = name + ": " + (value == "true" ? "false" : "true");
  } else if (op < 70 && str) {
    static const std::vector<std::string> kStrings = {"\"\"", "\"/no/such/file.textproto\"", "\"x\"", "\"a:b:c\"",
                                                      "\"127.0.0.1:99999\"", "\"../../etc/passwd\""};
    l = name + ": " + kStrings[pick(kStrings.size())];
  } else if (op < 78) {  // the field given twice, the second time with another value
    ls.insert(ls.begin() + static_cast<long>(li) + 1, name + ": " + (number ? "1" : value));
  } else if (op < 84) {  // a line dropped
    ls.erase(ls.begin() + static_cast<long>(li));
  } else {  // an unknown field beside it
    ls.insert(ls.begin() + static_cast<long>(li), name.substr(0, name.find_first_not_of(' ')) + "no_such_field: 1");
  }
  return join(ls);
}

// Runs the closed loop with an accepted file of `kind` in it; "" if every output stayed finite,
// else what was not.
std::string run_accepted(const std::string& kind, const std::string& path) {
  fixtures::ClosedLoopOptions o;
  o.controller = default_controller("stiffness");  // the cheapest controller; its own kind when fuzzed
  o.duration_s = kRunDurationS;
  if (kind == "plant") o.plant = load_config(path, default_plant());
  if (kind == "controller") o.controller = load_config(path, default_controller());
  if (kind == "force") o.force = load_config(path, default_force_estimator());
  if (kind == "scenario") o.scenario = load_scenario(path, default_arm());
  if (kind == "planner") {
    const config::PlannerConfig p = load_config(path, default_planner());
    o.ref_samples = static_cast<int>(p.horizon_samples());
    o.ref_period_s = p.sample_period_s();
  }
  // Not the thesis's empi (its horizon costs a second a run): a fuzzed controller keeps its kind
  // unless it is one of the slow optimizers.
  if (kind == "controller" && (o.controller.kind() == "nlp" || o.controller.kind() == "bfgs")) return "skipped";
  const fixtures::ClosedLoopResult r = fixtures::run_closed_loop(o);
  if (!r.finite) return "non-finite commands or state" + (r.error.empty() ? std::string() : ": " + r.error);
  for (size_t i = 0; i < r.series.size(); ++i)
    if (!std::isfinite(r.series.x_m[i]) || !std::isfinite(r.series.y_m[i]) || !std::isfinite(r.series.fn_n[i]))
      return "non-finite state at step " + std::to_string(i);
  if (r.series.size() == 0) return "no step ran";
  return "";
}

TEST(ConfigFuzz, EveryMutationOfEveryKindIsRefusedWithItsPlaceOrRunsFinite) {
  std::mt19937_64 rng(25);  // fixed seed: the same cases every run
  const std::vector<std::string> kinds = config_kinds();
  ASSERT_GE(kinds.size(), 10u);
  std::map<std::string, int> accepted, refused, ran;
  for (const std::string& kind : kinds) {
    std::unique_ptr<google::protobuf::Message> def = default_for(kind);
    // A launch file needs a component (each started from its kind's default configuration).
    if (kind == "launch") merge_text("launch", "component { kind: \"plant\" }\ncomponent { kind: \"planner\" }\n", def.get());
    const std::string base = to_text(*def);
    const fs::path p = scratch_dir() / (kind + ".textproto");
    // The printed default itself passes: the mutations start from a good file.
    { std::ofstream(p) << base; }
    ASSERT_NO_THROW(check_file(kind, p.string())) << kind;
    // The mutated file's place; a launch file's or planner's refusal may be in a file it names (a
    // component's configuration, a scenario), placed in that file.
    const std::string own = std::regex_replace(p.string(), std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
    const std::regex place(std::string(kind) == "launch" || std::string(kind) == "planner" ? std::string(R"([^\s:]+:\d+:\d+: )") : own + R"(:\d+:\d+: )");
    for (int i = 0; i < kMutationsPerKind; ++i) {
      std::string text = mutate(base, rng);
      if (rng() % 3 == 0) text = mutate(text, rng);  // sometimes two edits
      { std::ofstream(p) << text; }
      bool ok = false;
      try {
        check_file(kind, p.string());
        ok = true;
      } catch (const ConfigError& e) {
        ++refused[kind];
        EXPECT_TRUE(std::regex_search(std::string(e.what()), place))
            << kind << " case " << i << ": the refusal does not say file:line:col:\n" << e.what() << "\ntext:\n" << text;
      } catch (const std::exception& e) {
        ADD_FAILURE() << kind << " case " << i << ": not a ConfigError: " << e.what() << "\ntext:\n" << text;
      }
      if (!ok) continue;
      ++accepted[kind];
      const bool runnable = kind == "plant" || kind == "controller" || kind == "force" || kind == "scenario" || kind == "planner";
      if (runnable && ran[kind] < kRunsPerKind && text != base) {
        std::string why;
        try {
          why = run_accepted(kind, p.string());
        } catch (const std::exception& e) {
          why = std::string("threw: ") + e.what();
        }
        if (why == "skipped") continue;
        ++ran[kind];
        EXPECT_EQ(why, "") << kind << " case " << i << ": accepted, but the closed loop's outputs are not finite\ntext:\n" << text;
      }
    }
  }
  for (const std::string& kind : kinds) {
    // Both outcomes occur for every kind: the sweep exercises the checks, not only the parser.
    EXPECT_GT(refused[kind], kMutationsPerKind / 10) << kind;
    EXPECT_GT(accepted[kind], kMutationsPerKind / 20) << kind;
    std::printf("%-10s %3d accepted, %3d refused, %d run\n", kind.c_str(), accepted[kind], refused[kind], ran[kind]);
  }
  for (const char* kind : {"plant", "controller", "force", "scenario", "planner"}) EXPECT_GT(ran[kind], 0) << kind;
  fs::remove_all(scratch_dir());
}

}  // namespace
}  // namespace foresight
