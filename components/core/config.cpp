#include "config.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace foresight {

namespace pb = google::protobuf;


// ------------------------------------------------------------------------------------------ defaults

config::RuntimeConfig default_runtime() {
  config::RuntimeConfig r;
  r.set_robot_id(1);
  r.set_clock(config::LOCKSTEP);
  r.set_control_period_s(0.001);
  r.set_duration_s(8.0);
  r.set_start_timeout_s(20.0);
  r.set_step_timeout_s(10.0);
  return r;
}

void set2(pb::RepeatedField<double>* f, double a, double b) {
  f->Clear();
  f->Add(a);
  f->Add(b);
}

namespace {
// Every field, set or not: proto3 text leaves out zeros and false, and a file merged over a default
// must restore those too (a generated configuration says everything).
void print_all(const pb::Message& m, int indent, std::string* out) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  const std::string pad(static_cast<size_t>(indent), ' ');
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const bool msg = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE;
    if (f->is_repeated()) {
      const int n = r->FieldSize(m, f);
      if (msg) {
        for (int k = 0; k < n; ++k) {
          *out += pad + f->name() + " {\n";
          print_all(r->GetRepeatedMessage(m, f, k), indent + 2, out);
          *out += pad + "}\n";
        }
      } else if (n > 0) {
        *out += pad + f->name() + ": [";
        for (int k = 0; k < n; ++k) {
          std::string v;
          pb::TextFormat::PrintFieldValueToString(m, f, k, &v);
          *out += (k ? ", " : "") + v;
        }
        *out += "]\n";
      }
    } else if (msg) {
      *out += pad + f->name() + " {\n";
      print_all(r->GetMessage(m, f), indent + 2, out);
      *out += pad + "}\n";
    } else {
      std::string v;
      pb::TextFormat::PrintFieldValueToString(m, f, -1, &v);
      *out += pad + f->name() + ": " + v + "\n";
    }
  }
}
}  // namespace

std::string to_text(const pb::Message& m) {
  std::string out;
  print_all(m, 0, &out);
  return out;
}

// ------------------------------------------------------------------------------------------ parsing

ConfigSource::ConfigSource(std::string file, std::string text)
    : file_(std::move(file)), text_(std::move(text)) {}

std::string ConfigSource::where(const pb::Message& root, const std::string& path, int index) const {
  const pb::Descriptor* d = root.GetDescriptor();
  if (view_absent_) return file_;
  // ParseInfoTree's getters are non-const in protobuf 3.21.
  auto* tree = const_cast<pb::TextFormat::ParseInfoTree*>(view_ ? view_ : &tree_);
  std::stringstream ss(path);
  std::string part;
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  for (size_t i = 0; i < parts.size() && d && tree; ++i) {
    const pb::FieldDescriptor* f = d->FindFieldByName(parts[i]);
    if (!f) break;
    if (i + 1 == parts.size()) {
      const int idx = f->is_repeated() ? (index < 0 ? 0 : index) : -1;
      auto loc = tree->GetLocation(f, idx);
      if (loc.line < 0 && idx > 0) loc = tree->GetLocation(f, 0);  // a list's elements may share one location
      if (loc.line >= 0) return file_ + ":" + std::to_string(loc.line + 1) + ":" + std::to_string(loc.column + 1);
      break;
    }
    tree = tree->GetTreeForNested(f, f->is_repeated() ? 0 : -1);
    d = f->message_type();
  }
  return file_;
}

std::unique_ptr<ConfigSource> ConfigSource::nested(const pb::Message& root, const std::string& field) const {
  auto view = std::make_unique<ConfigSource>(file_, text_);
  auto* tree = const_cast<pb::TextFormat::ParseInfoTree*>(view_ ? view_ : &tree_);
  const pb::FieldDescriptor* f = root.GetDescriptor()->FindFieldByName(field);
  view->view_ = f && !view_absent_ ? tree->GetTreeForNested(f, -1) : nullptr;
  view->view_absent_ = view->view_ == nullptr;
  return view;
}

std::unique_ptr<ConfigSource> nested_source(const ConfigSource* src, const pb::Message& root, const std::string& field) {
  return src ? src->nested(root, field) : nullptr;
}

namespace {

class Collector : public pb::io::ErrorCollector {
 public:
  explicit Collector(std::string file) : file_(std::move(file)) {}
  void AddError(int line, int column, const std::string& message) override {
    errors += file_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message + "\n";
  }
  void AddWarning(int line, int column, const std::string& message) override {
    AddError(line, column, "warning: " + message);
  }
  std::string errors;

 private:
  std::string file_;
};

// Clears in `dst` every repeated field that is non-empty in `src`, recursively, so that a list
// given in a file replaces the default's list instead of extending it.
void clear_named_repeated(const pb::Message& src, pb::Message* dst) {
  const pb::Reflection* rs = src.GetReflection();
  const pb::Reflection* rd = dst->GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  rs->ListFields(src, &fields);
  for (const auto* f : fields) {
    if (f->is_repeated()) {
      rd->ClearField(dst, f);
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      clear_named_repeated(rs->GetMessage(src, f), rd->MutableMessage(dst, f));
    }
  }
}

}  // namespace

namespace {

// "file:line:col: " of a tokenizer position.
std::string at(const std::string& file, int line, int column) {
  return file + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": ";
}

// A field given twice in one message of the text. protobuf's parser refuses a repeated singular
// field only when the first value differs from the field's default (proto3 has no presence), so
// `kp: 0 kp: 5` passed as 5: the text is walked here, message by message, and a singular field
// named twice is refused where it is named again.
void refuse_duplicates(const std::string& file, const std::string& text, const pb::Descriptor* root,
                       std::string* errors) {
  pb::io::ArrayInputStream in(text.data(), static_cast<int>(text.size()));
  Collector quiet(file);  // syntax errors are the parser's to report
  pb::io::Tokenizer tok(&in, &quiet);
  tok.set_comment_style(pb::io::Tokenizer::SH_COMMENT_STYLE);
  struct Level {
    const pb::Descriptor* d;
    std::vector<const pb::FieldDescriptor*> seen;
  };
  std::vector<Level> stack{{root, {}}};
  using T = pb::io::Tokenizer;
  auto next = [&] { return tok.Next(); };
  next();
  while (tok.current().type != T::TYPE_END) {
    const auto& t = tok.current();
    if (t.text == "}" || t.text == ">") {
      if (stack.size() > 1) stack.pop_back();
      next();
      continue;
    }
    if (t.text == "," || t.text == ";" || t.type != T::TYPE_IDENTIFIER) {
      next();
      continue;
    }
    Level& lv = stack.back();
    const pb::FieldDescriptor* f = lv.d ? lv.d->FindFieldByName(t.text) : nullptr;
    if (f && !f->is_repeated()) {
      if (std::find(lv.seen.begin(), lv.seen.end(), f) != lv.seen.end())
        *errors += at(file, t.line, t.column) + "field '" + f->name() + "' is given twice in one message\n";
      lv.seen.push_back(f);
    }
    next();
    if (tok.current().text == ":") next();
    const std::string open = tok.current().text;
    if (open == "{" || open == "<") {
      stack.push_back({f && f->message_type() ? f->message_type() : nullptr, {}});
      next();
    } else if (open == "[") {  // a list (of values or of messages): skip to its matching end
      int depth = 0;
      do {
        if (tok.current().text == "[") ++depth;
        if (tok.current().text == "]") --depth;
        next();
      } while (depth > 0 && tok.current().type != T::TYPE_END);
    } else {  // one value: a sign and a token, or adjacent strings
      if (tok.current().text == "-") next();
      const bool str = tok.current().type == T::TYPE_STRING;
      next();
      while (str && tok.current().type == T::TYPE_STRING) next();
    }
  }
}

// An enum field holding a number its enum does not name (proto3 enums are open: `model: 12`
// parses): refused with the field's place.
void refuse_unknown_enums(const pb::Message& m, const ConfigSource& src, const pb::Message& root,
                          const std::string& prefix, std::string* errors) {
  const pb::Reflection* r = m.GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  r->ListFields(m, &fields);
  for (const auto* f : fields) {
    const std::string path = prefix + f->name();
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_ENUM) {
      const int n = f->is_repeated() ? r->FieldSize(m, f) : 1;
      for (int i = 0; i < n; ++i) {
        const int v = f->is_repeated() ? r->GetRepeatedEnumValue(m, f, i) : r->GetEnumValue(m, f);
        if (f->enum_type()->FindValueByNumber(v)) continue;
        std::string names;
        for (int k = 0; k < f->enum_type()->value_count(); ++k)
          names += (k ? ", " : "") + f->enum_type()->value(k)->name();
        *errors += src.where(root, path, f->is_repeated() ? i : -1) + ": field '" + path + "' has no value " +
                   std::to_string(v) + " (one of " + names + ")\n";
      }
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE && !f->is_repeated()) {
      refuse_unknown_enums(r->GetMessage(m, f), src, root, path + ".", errors);
    }
  }
}

}  // namespace

void merge_text(const std::string& file, const std::string& text, pb::Message* msg, ConfigSource* source) {
  Collector errors(file);
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  std::unique_ptr<pb::Message> scratch(msg->New());
  ConfigSource local(file, text);
  ConfigSource* src = source ? source : &local;
  parser.WriteLocationsTo(src->tree());
  if (!parser.ParseFromString(text, scratch.get())) throw ConfigError(errors.errors);
  std::string refused;
  refuse_duplicates(file, text, msg->GetDescriptor(), &refused);
  refuse_unknown_enums(*scratch, *src, *scratch, "", &refused);
  if (!refused.empty()) throw ConfigError(refused);
  clear_named_repeated(*scratch, msg);
  pb::TextFormat::Parser merger;
  if (!merger.MergeFromString(text, msg)) throw ConfigError(file + ": could not be merged");
}

std::pair<std::string, std::string> split_fields(const std::string& text,
                                                 const std::function<bool(const std::string&)>& first) {
  std::string a = text, b = text;
  auto blank = [](std::string* t, size_t from, size_t to) {
    for (size_t i = from; i < to && i < t->size(); ++i)
      if ((*t)[i] != '\n' && (*t)[i] != '\t') (*t)[i] = ' ';
  };
  const size_t n = text.size();
  size_t i = 0;
  auto space = [&] {  // whitespace and # comments
    while (i < n) {
      if (std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      else if (text[i] == '#') { while (i < n && text[i] != '\n') ++i; }
      else break;
    }
  };
  auto quoted = [&] {  // a string from its opening quote; false if it does not end on its line
    const char q = text[i++];
    while (i < n && text[i] != q && text[i] != '\n') i += text[i] == '\\' ? 2 : 1;
    if (i >= n || text[i] != q) return false;
    ++i;
    return true;
  };
  auto group = [&] {  // { ... }, < ... > or [ ... ] with nesting, strings and comments: to its end
    int depth = 0;
    while (i < n) {
      const char c = text[i];
      if (c == '"' || c == '\'') { if (!quoted()) return false; continue; }
      if (c == '#') { while (i < n && text[i] != '\n') ++i; continue; }
      if (c == '{' || c == '<' || c == '[') ++depth;
      if (c == '}' || c == '>' || c == ']') --depth;
      ++i;
      if (depth == 0) return true;
    }
    return false;
  };
  for (;;) {
    space();
    if (i >= n) break;
    const size_t start = i;
    bool ok = std::isalpha(static_cast<unsigned char>(text[i])) || text[i] == '_';
    while (ok && i < n && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) ++i;
    const std::string name = ok ? text.substr(start, i - start) : std::string();
    if (ok) {
      space();
      if (i < n && text[i] == ':') { ++i; space(); }
      if (i >= n) ok = false;
      else if (text[i] == '{' || text[i] == '<' || text[i] == '[') ok = group();
      else if (text[i] == '"' || text[i] == '\'') {
        ok = quoted();
        for (size_t j = i; ok; j = i) {  // adjacent strings are one
          space();
          if (i < n && (text[i] == '"' || text[i] == '\'')) ok = quoted();
          else { i = j; break; }
        }
      } else {
        const size_t v = i;
        while (i < n && !std::isspace(static_cast<unsigned char>(text[i])) && !std::strchr(",;{}[]<>#:\"'", text[i])) ++i;
        ok = i > v;
      }
    }
    if (!ok) {  // not a field: the rest is the first text's (its parser says what is wrong)
      blank(&b, start, n);
      break;
    }
    const size_t after = i;
    space();
    if (i < n && (text[i] == ',' || text[i] == ';')) ++i;
    else i = after;
    blank(first(name) ? &b : &a, start, i);
  }
  return {a, b};
}

std::unique_ptr<ConfigSource> merge_file(const std::string& path, pb::Message* msg) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(path + ": is a directory, not a configuration file");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot be read");
  auto src = std::make_unique<ConfigSource>(path, ss.str());
  merge_text(path, src->text(), msg, src.get());
  return src;
}

// ------------------------------------------------------------------------------------------ checks

namespace {

// Resolves a dotted path to (message, field) in root; nullptr field if absent.
std::pair<const pb::Message*, const pb::FieldDescriptor*> resolve(const pb::Message& root,
                                                                   const std::string& path) {
  const pb::Message* m = &root;
  std::stringstream ss(path);
  std::string part;
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  for (size_t i = 0; i < parts.size(); ++i) {
    const pb::FieldDescriptor* f = m->GetDescriptor()->FindFieldByName(parts[i]);
    if (!f) return {m, nullptr};
    if (i + 1 == parts.size()) return {m, f};
    m = &m->GetReflection()->GetMessage(*m, f);
  }
  return {m, nullptr};
}

double number(const pb::Message& m, const pb::FieldDescriptor* f, int idx) {
  const pb::Reflection* r = m.GetReflection();
  using F = pb::FieldDescriptor;
  switch (f->cpp_type()) {
    case F::CPPTYPE_DOUBLE: return idx < 0 ? r->GetDouble(m, f) : r->GetRepeatedDouble(m, f, idx);
    case F::CPPTYPE_FLOAT: return idx < 0 ? r->GetFloat(m, f) : r->GetRepeatedFloat(m, f, idx);
    case F::CPPTYPE_INT32: return idx < 0 ? r->GetInt32(m, f) : r->GetRepeatedInt32(m, f, idx);
    case F::CPPTYPE_UINT32: return idx < 0 ? r->GetUInt32(m, f) : r->GetRepeatedUInt32(m, f, idx);
    case F::CPPTYPE_INT64: return static_cast<double>(idx < 0 ? r->GetInt64(m, f) : r->GetRepeatedInt64(m, f, idx));
    case F::CPPTYPE_UINT64: return static_cast<double>(idx < 0 ? r->GetUInt64(m, f) : r->GetRepeatedUInt64(m, f, idx));
    default: return std::nan("");
  }
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

template <typename Pred>
Checker& Checker::each(const std::string& path, Pred pred, const std::string& what) {
  auto [m, f] = resolve(root_, path);
  if (!f) return fail(path, "is not a field of " + root_.GetDescriptor()->full_name());
  const int n = f->is_repeated() ? m->GetReflection()->FieldSize(*m, f) : 1;
  for (int i = 0; i < n; ++i) {
    const int idx = f->is_repeated() ? i : -1;
    const double v = number(*m, f, idx);
    if (!pred(v)) {
      const std::string loc = source_ ? source_->where(root_, path, idx) : std::string("<default>");
      const std::string name = f->is_repeated() ? path + "[" + std::to_string(i) + "]" : path;
      errors_.push_back(loc + ": field '" + name + "' " + what + " (got " + fmt(v) + ")");
    }
  }
  return *this;
}

// A bound is meaningless for NaN or ±inf: those are refused as "must be finite" first.
Checker& Checker::positive(const std::string& p) {
  finite(p);
  return each(p, [](double v) { return !std::isfinite(v) || v > 0; }, "must be > 0");
}
Checker& Checker::non_negative(const std::string& p) {
  finite(p);
  return each(p, [](double v) { return !std::isfinite(v) || v >= 0; }, "must be >= 0");
}
Checker& Checker::finite(const std::string& p) {
  return each(p, [](double v) { return std::isfinite(v); }, "must be finite");
}
Checker& Checker::all_finite() {
  all_finite_under(root_, "");
  return *this;
}
void Checker::all_finite_under(const pb::Message& m, const std::string& prefix) {
  using F = pb::FieldDescriptor;
  const pb::Descriptor* d = m.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const F* f = d->field(i);
    if (f->cpp_type() == F::CPPTYPE_MESSAGE) {
      if (!f->is_repeated()) all_finite_under(m.GetReflection()->GetMessage(m, f), prefix + f->name() + ".");
    } else if (f->cpp_type() == F::CPPTYPE_DOUBLE || f->cpp_type() == F::CPPTYPE_FLOAT) {
      const std::string path = prefix + f->name();
      // Each field reported once, even where a range check already refused it as not finite.
      bool bad = false;
      const int n = f->is_repeated() ? m.GetReflection()->FieldSize(m, f) : 1;
      for (int k = 0; k < n; ++k) bad |= !std::isfinite(number(m, f, f->is_repeated() ? k : -1));
      if (!bad) continue;
      const std::string already = ": field '" + path;
      bool reported = false;
      for (const auto& e : errors_) reported |= e.find(already + "'") != std::string::npos || e.find(already + "[") != std::string::npos;
      if (!reported) finite(path);
    }
  }
}
Checker& Checker::in_range(const std::string& p, double lo, double hi) {
  finite(p);
  return each(p, [=](double v) { return !std::isfinite(v) || (v >= lo && v <= hi); },
              "must be in [" + fmt(lo) + ", " + fmt(hi) + "]");
}
Checker& Checker::count(const std::string& path, int lo, int hi) {
  auto [m, f] = resolve(root_, path);
  if (!f || !f->is_repeated()) return fail(path, "is not a repeated field");
  const int n = m->GetReflection()->FieldSize(*m, f);
  if (n < lo || n > hi) {
    const std::string loc = source_ ? source_->where(root_, path, 0) : std::string("<default>");
    errors_.push_back(loc + ": field '" + path + "' must have " +
                      (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                      " values (got " + std::to_string(n) + ")");
  }
  return *this;
}
Checker& Checker::one_of(const std::string& path, const std::vector<std::string>& allowed) {
  auto [m, f] = resolve(root_, path);
  if (!f || f->cpp_type() != pb::FieldDescriptor::CPPTYPE_STRING) return fail(path, "is not a string field");
  const std::string v = m->GetReflection()->GetString(*m, f);
  for (const auto& a : allowed)
    if (a == v) return *this;
  std::string all;
  for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
  const std::string loc = source_ ? source_->where(root_, path) : std::string("<default>");
  errors_.push_back(loc + ": field '" + path + "' must be one of " + all + " (got '" + v + "')");
  return *this;
}
Checker& Checker::fail(const std::string& path, const std::string& why) {
  const std::string loc = source_ ? source_->where(root_, path) : std::string("<default>");
  errors_.push_back(loc + ": field '" + path + "' " + why);
  return *this;
}
Checker& Checker::fail_at(const std::string& path, int index, const std::string& why) {
  const std::string loc = source_ ? source_->where(root_, path, index) : std::string("<default>");
  errors_.push_back(loc + ": field '" + path + "[" + std::to_string(index) + "]' " + why);
  return *this;
}
void Checker::throw_if_any() const {
  if (errors_.empty()) return;
  std::string all;
  for (const auto& e : errors_) all += e + "\n";
  throw ConfigError(all);
}

void check_runtime(Checker& c, const std::string& prefix) {
  c.in_range(prefix + "runtime.control_period_s", 1e-5, 1.0)
      .in_range(prefix + "runtime.duration_s", 1e-9, kMaxRunDurationS)
      .positive(prefix + "runtime.start_timeout_s").positive(prefix + "runtime.step_timeout_s")
      .in_range(prefix + "dds.domain_id", 0, 230);
}

}  // namespace foresight
