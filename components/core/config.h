// Configuration files: protobuf text format over the schema of idl/config.proto. A file is merged
// over the component's full default (so a file names only what it changes), checked, and refused
// with file:line:column and the field at fault before anything starts.
#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/repeated_field.h>
#include <google/protobuf/text_format.h>

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "config.pb.h"

namespace foresight {

// A configuration was refused; what() is "file:line:col: field 'x' ... (got ...)" lines.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The runtime every component shares (clock, period, duration, timeouts). Each component's own
// default and checks live beside its library (plant/plant_config.h, planner/planner_config.h,
// estimator/estimator_config.h, mpc/controller_config.h, launch_config.h, recorder_config.h,
// gateway/gateway_config.h); the registry of every kind is the program's (apps/component_kinds.h).
config::RuntimeConfig default_runtime();

// Replaces a repeated double field by the two values (a, b): joint 1 and 2, or x and y.
void set2(google::protobuf::RepeatedField<double>* f, double a, double b);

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
  // A view of this source for the message in field `field` of `root` (a nested configuration, as
  // the emulator's plant, checked by its own validate): its places are found inside that field.
  // The view reads this source's tree, which must outlive it.
  std::unique_ptr<ConfigSource> nested(const google::protobuf::Message& root, const std::string& field) const;

 private:
  std::string file_;
  std::string text_;
  google::protobuf::TextFormat::ParseInfoTree tree_;
  const google::protobuf::TextFormat::ParseInfoTree* view_ = nullptr;  // nested(): the field's tree
  bool view_absent_ = false;  // nested() of a field the text does not name: no place inside it
};

// src->nested(root, field), or nullptr for no source (a default).
std::unique_ptr<ConfigSource> nested_source(const ConfigSource* src, const google::protobuf::Message& root,
                                            const std::string& field);

// Merges `text` (named `file` in messages) over `msg`: scalars replace, repeated fields named in the
// text replace the default's list, sub-messages merge. Throws ConfigError on a syntax or field error.
void merge_text(const std::string& file, const std::string& text, google::protobuf::Message* msg,
                ConfigSource* source = nullptr);

// Splits a text of fields at its top level: each top-level field whose name `first` accepts stays in
// the first text, every other one goes to the second. Each text keeps the other's characters as
// blanks (newlines and tabs kept), so an error in either points at its line and column in `text`.
// A text that does not scan (a syntax error) goes to the first whole from that point on.
std::pair<std::string, std::string> split_fields(const std::string& text,
                                                 const std::function<bool(const std::string& name)>& first);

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
  // Every double and float field of the root message, nested ones and lists too (not those inside
  // repeated messages, which their own checks cover), must be finite: no NaN or ±inf anywhere.
  Checker& all_finite();
  Checker& one_of(const std::string& path, const std::vector<std::string>& allowed);
  Checker& fail(const std::string& path, const std::string& why);
  // The same, placed at element `index` of a repeated field.
  Checker& fail_at(const std::string& path, int index, const std::string& why);
  void throw_if_any() const;
  bool ok() const { return errors_.empty(); }

 private:
  template <typename Pred>
  Checker& each(const std::string& path, Pred pred, const std::string& what);
  void all_finite_under(const google::protobuf::Message& m, const std::string& prefix);
  const google::protobuf::Message& root_;
  const ConfigSource* source_;
  std::vector<std::string> errors_;
};

// The longest run any component or scenario may ask for, s: the sim's own bound (`foresight sim`),
// so that a scenario of 1e9 s is refused by `config --check` with its line, not by a timeout.
inline constexpr double kMaxRunDurationS = 600.0;

// Checks of the shared `runtime` and `dds` sections of a component configuration whose fields sit
// under `prefix` ("" at the root, "plant." for a nested one).
void check_runtime(Checker& c, const std::string& prefix);

// Each component's checks are overloads `void validate(const config::X&, const ConfigSource*)` in
// namespace foresight, declared beside the component (see default_runtime above); load_config finds
// the one for M by argument-dependent lookup on ConfigSource once its header is included.

// Loads a component configuration: default, merged file (if path non-empty), validated.
template <typename M>
M load_config(const std::string& path, M defaults) {
  std::unique_ptr<ConfigSource> src;
  if (!path.empty()) src = merge_file(path, &defaults);
  validate(defaults, src.get());
  return defaults;
}

}  // namespace foresight
