// Configuration files: protobuf text format over the schema of idl/config.proto. A file is merged
// over the component's full default (so a file names only what it changes), checked, and refused
// with file:line:column and the field at fault before anything starts.
#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "config.pb.h"

namespace foresight {

// A configuration was refused; what() is "file:line:col: field 'x' ... (got ...)" lines.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The full default of each component's configuration (thesis values).
config::RuntimeConfig default_runtime();
config::ArmConfig default_arm();
config::EnvironmentConfig default_environment();
config::PlantConfig default_plant();
config::PlannerConfig default_planner();
config::ControllerConfig default_controller(const std::string& kind = "stiffness");
config::ForceEstimatorConfig default_force_estimator();
config::RlsConfig default_rls();
config::RecorderConfig default_recorder();
config::GatewayConfig default_gateway();
config::Scenario thesis_scenario();
config::LaunchFile default_launch();

// Names accepted by default_for() / `foresight config --print-default`.
std::vector<std::string> config_kinds();
// The default message of a component kind ("plant", "planner", "controller", ...); throws on unknown.
std::unique_ptr<google::protobuf::Message> default_for(const std::string& kind);

// Text of a message in the file format, every field included (zeros and false too), so that the
// text merged over any default gives back exactly this message.
std::string to_text(const google::protobuf::Message& m);

// Where fields of a parsed file stand; used to point at the field at fault.
class ConfigSource {
 public:
  ConfigSource(std::string file, std::string text);
  const std::string& file() const { return file_; }
  const std::string& text() const { return text_; }
  google::protobuf::TextFormat::ParseInfoTree* tree() { return &tree_; }
  // "file:line:col" of a dotted field path ("environment.stiffness_n_m"), or "file" if absent.
  std::string where(const google::protobuf::Message& root, const std::string& path, int index = -1) const;

 private:
  std::string file_;
  std::string text_;
  google::protobuf::TextFormat::ParseInfoTree tree_;
};

// Merges `text` (named `file` in messages) over `msg`: scalars replace, repeated fields named in the
// text replace the default's list, sub-messages merge. Throws ConfigError on a syntax or field error.
void merge_text(const std::string& file, const std::string& text, google::protobuf::Message* msg,
                ConfigSource* source = nullptr);

// Reads a file and merges it over msg; throws ConfigError naming the file if it cannot be read.
std::unique_ptr<ConfigSource> merge_file(const std::string& path, google::protobuf::Message* msg);

// Collects range errors against a parsed message; throw_if_any() raises them all at once.
class Checker {
 public:
  Checker(const google::protobuf::Message& root, const ConfigSource* source)
      : root_(root), source_(source) {}
  // Scalar (or every element of a repeated) double/int field at `path` must satisfy lo < v (open) etc.
  Checker& positive(const std::string& path);
  Checker& non_negative(const std::string& path);
  Checker& in_range(const std::string& path, double lo, double hi);
  Checker& count(const std::string& path, int lo, int hi);  // repeated field size in [lo, hi]
  Checker& finite(const std::string& path);
  Checker& one_of(const std::string& path, const std::vector<std::string>& allowed);
  Checker& fail(const std::string& path, const std::string& why);
  void throw_if_any() const;
  bool ok() const { return errors_.empty(); }

 private:
  template <typename Pred>
  Checker& each(const std::string& path, Pred pred, const std::string& what);
  const google::protobuf::Message& root_;
  const ConfigSource* source_;
  std::vector<std::string> errors_;
};

// Checks of each component's configuration; throws ConfigError with every problem found.
void validate(const config::PlantConfig& c, const ConfigSource* src);
void validate(const config::PlannerConfig& c, const ConfigSource* src);
void validate(const config::ControllerConfig& c, const ConfigSource* src);
void validate(const config::Scenario& c, const ConfigSource* src);
void validate(const config::RecorderConfig& c, const ConfigSource* src);
void validate(const config::ForceEstimatorConfig& c, const ConfigSource* src);
void validate(const config::RlsConfig& c, const ConfigSource* src);
void validate(const config::LaunchFile& c, const ConfigSource* src);

// Loads a component configuration: default, merged file (if path non-empty), validated.
template <typename M>
M load_config(const std::string& path, M defaults) {
  std::unique_ptr<ConfigSource> src;
  if (!path.empty()) src = merge_file(path, &defaults);
  validate(defaults, src.get());
  return defaults;
}

}  // namespace foresight
