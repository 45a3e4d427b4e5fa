#include "config.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>

#include <cmath>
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

config::ArmConfig default_arm() {  // Table 6.1
  config::ArmConfig a;
  a.set_l1_m(0.2195);
  a.set_l2_m(0.271);
  a.set_r1_m(0.16);
  a.set_r2_m(0.13);
  a.set_m1_kg(12.88);
  a.set_m2_kg(4.05);
  a.set_i1_kgm2(0.2);
  a.set_i2_kgm2(0.04);
  return a;
}

config::EnvironmentConfig default_environment() {  // DESIGN.md §5
  config::EnvironmentConfig e;
  e.set_wall_x_m(0.40);
  e.set_tip_radius_m(0.01);
  e.set_stiffness_n_m(5.0e4);
  e.set_restitution(0.5);
  e.set_mu_kinetic(0.2);
  e.set_mu_static(0.2);
  e.set_law(config::RESTITUTION);
  e.set_unload_band_m_s(0.002);
  e.set_restitution_speed_m_s(0.5);
  e.set_smooth_width_m(2.0e-4);
  e.set_surface_stick_band_m_s(1.0e-4);
  return e;
}

config::Scenario thesis_scenario() {  // DESIGN.md §5 (figure 6.7)
  config::Scenario s;
  s.set_name("thesis");
  s.add_start_m(0.30);
  s.add_start_m(0.10);
  auto seg = [&](double t_end, double x, double y, double f, double f_step, bool contact) {
    auto* g = s.add_segment();
    g->set_t_end_s(t_end);
    g->add_to_m(x);
    g->add_to_m(y);
    g->set_force_n(f);
    g->set_force_step_s(f_step);
    g->set_contact_expected(contact);
  };
  seg(1.0, 0.30, 0.10, 0, 0, false);     // hold A
  seg(2.0, 0.30, -0.05, 0, 0, false);    // A -> B
  seg(3.0, 0.395, -0.05, 0, 0, true);    // approach, 5 mm past the contact point
  seg(4.5, 0.395, -0.05, 10, 3.2, true); // hold, force step at 3.2 s
  seg(6.5, 0.395, 0.10, 10, 0, true);    // slide under 10 N
  seg(7.0, 0.30, 0.10, 0, 0, true);      // retreat
  seg(8.0, 0.30, 0.10, 0, 0, false);     // hold
  *s.mutable_environment() = default_environment();
  s.set_static_friction_ratio(1.1);
  return s;
}

namespace {
void set2(pb::RepeatedField<double>* f, double a, double b) {
  f->Clear();
  f->Add(a);
  f->Add(b);
}
}  // namespace

config::PlantConfig default_plant() {
  config::PlantConfig p;
  *p.mutable_runtime() = default_runtime();
  p.mutable_dds();
  *p.mutable_arm() = default_arm();
  auto* f = p.mutable_friction();
  f->set_model(config::COULOMB_STICTION);
  set2(f->mutable_kinetic_nm(), 4.386, 0.01492);               // Table 6.2
  set2(f->mutable_static_nm(), 1.1 * 4.386, 1.1 * 0.01492);   // DESIGN.md §5
  set2(f->mutable_viscous_nm_s_rad(), 0.0, 0.0);
  f->set_stick_band_rad_s(1.0e-4);
  f->set_stribeck_speed_rad_s(0.01);
  f->set_lugre_sigma0_nm_rad(1.0e4);
  f->set_lugre_sigma1_nm_s_rad(10.0);
  *p.mutable_environment() = default_environment();
  auto* in = p.mutable_integrator();
  in->set_step_s(0.0005);
  in->set_contact_substeps(8);
  in->set_locate_onset(true);
  auto* a = p.mutable_actuators();
  a->set_enabled(true);
  a->set_bandwidth_hz(120.0);
  a->set_resolution_bits(8);
  set2(a->mutable_limit_nm(), 90.0, 10.0);
  auto* e = p.mutable_encoders();
  e->set_enabled(true);
  set2(e->mutable_counts_per_rev(), 640000.0, 409600.0);
  e->set_velocity_filter_hz(200.0);
  auto* s = p.mutable_force_sensor();
  s->set_enabled(true);
  set2(s->mutable_offset_n(), 2.0, -1.0);
  s->set_noise_n(0.05);
  s->set_filter_hz(120.0);
  s->set_sample_hz(400.0);
  s->set_resolution_bits(12);
  s->set_range_n(100.0);
  s->set_platform_modes(false);
  set2(s->mutable_mode_hz(), 25.0, 30.0);
  s->set_mode_damping(0.02);
  set2(p.mutable_start_tip_m(), 0.30, 0.10);
  p.set_seed(1);
  return p;
}

config::PlannerConfig default_planner() {
  config::PlannerConfig p;
  *p.mutable_runtime() = default_runtime();
  p.mutable_dds();
  *p.mutable_scenario() = thesis_scenario();
  p.set_horizon_samples(161);  // 0.08 s at 0.5 ms: enough for every controller's horizon
  p.set_sample_period_s(0.0005);
  return p;
}

config::ControllerConfig default_controller(const std::string& kind) {
  config::ControllerConfig c;
  *c.mutable_runtime() = default_runtime();
  c.mutable_dds();
  c.set_kind(kind);
  auto* m = c.mutable_model();
  for (double t : {0.8893, 0.1356, 0.1705, 4.386, 0.01492}) m->add_theta(t);  // Table 6.2
  *m->mutable_arm() = default_arm();
  *c.mutable_model_environment() = default_environment();
  set2(c.mutable_torque_limit_nm(), 90.0, 10.0);
  c.set_use_filtered_force(false);
  auto* st = c.mutable_stiffness();
  set2(st->mutable_kp_n_m(), 2000.0, 2000.0);
  set2(st->mutable_kd_n_s_m(), 80.0, 80.0);
  st->set_force_gain(0.0);
  auto* im = c.mutable_impedance();
  set2(im->mutable_kp_n_m(), 2000.0, 2000.0);
  set2(im->mutable_kd_n_s_m(), 80.0, 80.0);
  set2(im->mutable_mass_kg(), 2.0, 2.0);
  im->set_force_kp(0.5);
  im->set_force_ki(20.0);
  auto* hy = c.mutable_hybrid();
  set2(hy->mutable_kp_n_m(), 2000.0, 2000.0);
  set2(hy->mutable_kd_n_s_m(), 80.0, 80.0);
  hy->set_force_kp(0.5);
  hy->set_force_ki(20.0);
  auto* em = c.mutable_empi();  // eq 6.31
  for (double q : {2e5, 2e5, 200.0, 200.0, 50.0}) em->add_q1(q);
  set2(em->mutable_q2(), 0.0, 0.0);
  em->set_horizon_s(0.02);
  em->set_step_s(0.0005);
  em->set_gamma_x(4.0);
  em->set_gamma_v(1.0);
  em->set_gamma_f(0.03);
  em->set_thesis(false);
  em->set_reevaluate_mx(false);
  em->set_max_iterations(40);
  em->set_tolerance(1e-6);
  em->set_directions(1);
  em->set_friction_band_rad_s(0.01);
  if (kind == "empi") {  // the improved law (mpc/empi.h); tuning from the closed-loop fixture
    em->set_directions(2);
    em->set_predicted_errors(true);
    em->set_cap_reference(true);
    em->set_estimate_wall(true);
    em->set_wall_gain(0.02);
    em->set_max_iterations(6);
    em->set_tolerance(1e-4);
    em->set_contact_preload_n(1.0);
    em->set_predictive_friction(true);
    em->set_predicted_band_rad_s(0.001);
    em->set_disturbance_gain(0.1);
    em->set_force_ki(8.0);
    em->set_surface_band_m_s(2e-4);
    em->set_surface_search(true);
    // Wall stiffness and position estimated in contact (mpc/wall_estimator.h); a predicted gap
    // costs while engaged. Tuned over plant seeds 1-20 with closed_loop_tune (tests/fixtures).
    em->set_estimate_stiffness(true);
    em->set_stiffness_delay_s(0.012);      // the force filter's lag (docs/estimators.md)
    em->set_stiffness_forgetting(1.0);     // none within a contact: each onset restarts the wall prior
    em->set_wall_sigma_m(2e-5);            // the onset position is good to ~20-30 µm at touch speed
    em->set_stiffness_sigma(4.0);
    em->set_gap_cost_n(5.0);
    em->set_contact_preload_depth_m(2e-5);  // 1 N at the believed K, 4 N at K ×4
    em->set_gamma_f(em->gamma_x() / c.model_environment().stiffness_n_m());  // γf = γx / K
  }
  if (kind == "pi") em->set_reevaluate_mx(true);
  if (kind == "empi-thesis") em->set_thesis(true);
  auto* bf = c.mutable_bfgs();  // eq 6.30
  for (double q : {1e4, 1e6, 0.1, 0.1, 10.0}) bf->add_q1(q);
  set2(bf->mutable_q2(), 0.0, 0.0);
  bf->set_horizon_s(0.04);
  bf->set_step_s(0.0005);
  bf->set_max_iterations(10);
  bf->set_tolerance(1e-4);
  auto* nl = c.mutable_nlp();
  for (double q : {1e4, 1e6, 0.1, 0.1, 10.0}) nl->add_q1(q);
  set2(nl->mutable_q2(), 1e-6, 1e-6);
  nl->set_horizon_s(0.04);
  nl->set_step_s(0.002);
  nl->set_max_iterations(100);
  nl->set_solve_period_s(0.05);
  nl->set_hessian("gauss-newton");
  return c;
}

config::ForceEstimatorConfig default_force_estimator() {
  config::ForceEstimatorConfig f;
  *f.mutable_runtime() = default_runtime();
  f.mutable_dds();
  f.set_bias_window_s(1.0);
  f.set_butterworth_order(2);
  f.set_cutoff_hz(50.0);
  f.set_notch_q(2.0);
  f.set_contact_on_n(2.0);
  f.set_contact_off_n(1.0);
  f.set_sample_hz(1000.0);
  set2(f.mutable_notch_hz(), 25.0, 30.0);  // platform modes (§6.2.4); lag in docs/estimators.md
  *f.mutable_arm() = default_arm();
  f.set_onset_lookback_s(0.064);
  f.set_rebias_after_contact(false);
  return f;
}

config::RlsConfig default_rls() {
  config::RlsConfig r;
  *r.mutable_runtime() = default_runtime();
  r.mutable_dds();
  r.set_forgetting(0.9995);
  r.set_covariance_max(1.0e-2);  // long-run trace bound of P (θ² units); see docs/estimators.md
  r.set_covariance_init(100.0);
  for (double t : {0.833, 0.1084, 0.1156, 0.0, 0.0}) r.add_theta0(t);  // eq 6.14
  r.set_min_speed_rad_s(0.05);
  r.set_derivative_cutoff_hz(20.0);
  r.set_publish_period_s(0.01);
  set2(r.mutable_torque_noise_nm(), 0.2, 0.02);  // 8-bit amplifier steps / √12, N·m
  r.set_actuator_bandwidth_hz(120.0);
  r.set_holdoff_s(0.05);
  r.set_skip_in_contact(true);
  r.set_covariance_min_eig(0.0);
  r.set_min_accel_rad_s2(1.0);
  return r;
}

config::RecorderConfig default_recorder() {
  config::RecorderConfig r;
  *r.mutable_runtime() = default_runtime();
  r.mutable_dds();
  r.set_out_file("run.mcap");
  r.set_chunk_period_s(0.25);
  r.set_compression("zstd");
  return r;
}

config::GatewayConfig default_gateway() {
  config::GatewayConfig g;
  *g.mutable_runtime() = default_runtime();
  g.mutable_dds();
  g.set_robot_address("127.0.0.1:15000");
  g.set_listen_port(15001);
  g.set_watchdog_timeout_s(0.05);
  set2(g.mutable_torque_limit_nm(), 90.0, 10.0);
  return g;
}

config::LaunchFile default_launch() {
  config::LaunchFile l;
  l.mutable_dds();
  l.set_timeout_s(600.0);
  return l;
}

std::vector<std::string> config_kinds() {
  return {"plant", "planner", "controller", "force", "rls", "recorder", "gateway", "scenario", "launch"};
}

std::unique_ptr<pb::Message> default_for(const std::string& kind) {
  if (kind == "plant") return std::make_unique<config::PlantConfig>(default_plant());
  if (kind == "planner") return std::make_unique<config::PlannerConfig>(default_planner());
  if (kind == "controller") return std::make_unique<config::ControllerConfig>(default_controller());
  if (kind == "force") return std::make_unique<config::ForceEstimatorConfig>(default_force_estimator());
  if (kind == "rls") return std::make_unique<config::RlsConfig>(default_rls());
  if (kind == "recorder") return std::make_unique<config::RecorderConfig>(default_recorder());
  if (kind == "gateway") return std::make_unique<config::GatewayConfig>(default_gateway());
  if (kind == "scenario") return std::make_unique<config::Scenario>(thesis_scenario());
  if (kind == "launch") return std::make_unique<config::LaunchFile>(default_launch());
  std::string all;
  for (const auto& k : config_kinds()) all += " " + k;
  throw ConfigError("unknown configuration kind '" + kind + "' (known:" + all + ")");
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
  // ParseInfoTree's getters are non-const in protobuf 3.21.
  auto* tree = const_cast<pb::TextFormat::ParseInfoTree*>(&tree_);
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
      if (loc.line >= 0) return file_ + ":" + std::to_string(loc.line + 1) + ":" + std::to_string(loc.column + 1);
      break;
    }
    tree = tree->GetTreeForNested(f, f->is_repeated() ? 0 : -1);
    d = f->message_type();
  }
  return file_;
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

void merge_text(const std::string& file, const std::string& text, pb::Message* msg, ConfigSource* source) {
  Collector errors(file);
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  std::unique_ptr<pb::Message> scratch(msg->New());
  if (source) parser.WriteLocationsTo(source->tree());
  if (!parser.ParseFromString(text, scratch.get())) throw ConfigError(errors.errors);
  clear_named_repeated(*scratch, msg);
  pb::TextFormat::Parser merger;
  if (!merger.MergeFromString(text, msg)) throw ConfigError(file + ": could not be merged");
}

std::unique_ptr<ConfigSource> merge_file(const std::string& path, pb::Message* msg) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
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

Checker& Checker::positive(const std::string& p) {
  return each(p, [](double v) { return std::isfinite(v) && v > 0; }, "must be > 0");
}
Checker& Checker::non_negative(const std::string& p) {
  return each(p, [](double v) { return std::isfinite(v) && v >= 0; }, "must be >= 0");
}
Checker& Checker::finite(const std::string& p) {
  return each(p, [](double v) { return std::isfinite(v); }, "must be finite");
}
Checker& Checker::in_range(const std::string& p, double lo, double hi) {
  return each(p, [=](double v) { return v >= lo && v <= hi; },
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
void Checker::throw_if_any() const {
  if (errors_.empty()) return;
  std::string all;
  for (const auto& e : errors_) all += e + "\n";
  throw ConfigError(all);
}

namespace {
void check_runtime(Checker& c, const std::string& prefix) {
  c.positive(prefix + "runtime.control_period_s").positive(prefix + "runtime.duration_s")
      .positive(prefix + "runtime.start_timeout_s").positive(prefix + "runtime.step_timeout_s")
      .in_range(prefix + "dds.domain_id", 0, 230);
}
void check_environment(Checker& c, const std::string& e) {
  c.finite(e + ".wall_x_m").positive(e + ".tip_radius_m").positive(e + ".stiffness_n_m")
      .in_range(e + ".restitution", 1e-6, 1.0).non_negative(e + ".mu_kinetic")
      .non_negative(e + ".mu_static").non_negative(e + ".unload_band_m_s")
      .positive(e + ".restitution_speed_m_s").positive(e + ".smooth_width_m")
      .non_negative(e + ".surface_stick_band_m_s");
}
void check_arm(Checker& c, const std::string& a) {
  for (const char* f : {"l1_m", "l2_m", "r1_m", "r2_m", "m1_kg", "m2_kg", "i1_kgm2", "i2_kgm2"})
    c.positive(a + "." + f);
}
}  // namespace

void validate(const config::PlantConfig& p, const ConfigSource* src) {
  Checker c(p, src);
  check_runtime(c, "");
  check_arm(c, "arm");
  check_environment(c, "environment");
  c.count("friction.kinetic_nm", 2, 2).count("friction.static_nm", 2, 2)
      .non_negative("friction.kinetic_nm").non_negative("friction.static_nm")
      .count("friction.viscous_nm_s_rad", 0, 2).non_negative("friction.viscous_nm_s_rad")
      .positive("friction.stick_band_rad_s").positive("friction.stribeck_speed_rad_s")
      .positive("integrator.step_s").in_range("integrator.contact_substeps", 1, 1000)
      .count("actuators.limit_nm", 2, 2).positive("actuators.limit_nm")
      .positive("actuators.bandwidth_hz").in_range("actuators.resolution_bits", 1, 32)
      .count("encoders.counts_per_rev", 2, 2).positive("encoders.counts_per_rev")
      .non_negative("encoders.velocity_filter_hz")
      .count("force_sensor.offset_n", 2, 2).finite("force_sensor.offset_n")
      .non_negative("force_sensor.noise_n").positive("force_sensor.filter_hz")
      .positive("force_sensor.sample_hz").in_range("force_sensor.resolution_bits", 1, 32)
      .positive("force_sensor.range_n").positive("force_sensor.mode_hz")
      .in_range("force_sensor.mode_damping", 0.0, 1.0)
      .count("q0_rad", 0, 2).finite("q0_rad").count("start_tip_m", 0, 2).finite("start_tip_m");
  if (p.q0_rad_size() == 1) c.fail("q0_rad", "needs 2 values");
  if (p.q0_rad_size() == 0 && p.start_tip_m_size() != 2) c.fail("start_tip_m", "needs 2 values when q0_rad is empty");
  for (int i = 0; i < std::min(p.friction().kinetic_nm_size(), p.friction().static_nm_size()); ++i)
    if (p.friction().static_nm(i) < p.friction().kinetic_nm(i))
      c.fail("friction.static_nm", "must be >= friction.kinetic_nm joint by joint");
  const double ratio = p.runtime().control_period_s() / p.integrator().step_s();
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1)
    c.fail("integrator.step_s", "must divide runtime.control_period_s into a whole number of steps");
  c.throw_if_any();
}

void validate(const config::Scenario& s, const ConfigSource* src) {
  Checker c(s, src);
  c.count("start_m", 2, 2).finite("start_m").count("segment", 1, 100000);
  check_environment(c, "environment");
  c.in_range("static_friction_ratio", 1.0, 10.0);
  double prev = 0;
  for (int i = 0; i < s.segment_size(); ++i) {
    const auto& g = s.segment(i);
    const std::string at = "segment";
    if (!(g.t_end_s() > prev))
      c.fail(at, "number " + std::to_string(i) + " ends at " + std::to_string(g.t_end_s()) +
                     " s, not after the previous end " + std::to_string(prev) + " s");
    if (g.to_m_size() != 0 && g.to_m_size() != 2) c.fail(at, "number " + std::to_string(i) + ": to_m needs 0 or 2 values");
    if (!std::isfinite(g.force_n()) || g.force_n() < 0) c.fail(at, "number " + std::to_string(i) + ": force_n must be >= 0");
    prev = g.t_end_s();
  }
  c.throw_if_any();
}

void validate(const config::PlannerConfig& p, const ConfigSource* src) {
  Checker c(p, src);
  check_runtime(c, "");
  c.in_range("horizon_samples", 1, 1024).positive("sample_period_s");
  c.throw_if_any();
  if (p.scenario_file().empty()) validate(p.scenario(), src);
}

void validate(const config::ControllerConfig& k, const ConfigSource* src) {
  Checker c(k, src);
  check_runtime(c, "");
  c.one_of("kind", {"stiffness", "impedance", "hybrid", "reduced", "empi", "empi-thesis", "pi",
                    "joint-sd", "bfgs", "nlp"});
  c.count("model.theta", 5, 5).finite("model.theta").count("torque_limit_nm", 2, 2).positive("torque_limit_nm");
  check_arm(c, "model.arm");
  check_environment(c, "model_environment");
  c.count("stiffness.kp_n_m", 2, 2).non_negative("stiffness.kp_n_m")
      .count("stiffness.kd_n_s_m", 2, 2).non_negative("stiffness.kd_n_s_m");
  c.count("empi.q1", 5, 5).non_negative("empi.q1").count("empi.q2", 2, 2).non_negative("empi.q2")
      .positive("empi.horizon_s").positive("empi.step_s").in_range("empi.max_iterations", 1, 10000);
  c.count("bfgs.q1", 5, 5).non_negative("bfgs.q1").positive("bfgs.horizon_s").positive("bfgs.step_s");
  c.count("nlp.q1", 5, 5).non_negative("nlp.q1").count("nlp.q2", 2, 2).non_negative("nlp.q2").positive("nlp.horizon_s")
      .positive("nlp.step_s").positive("nlp.solve_period_s").in_range("nlp.max_iterations", 1, 100000)
      .one_of("nlp.hessian", {"", "gauss-newton", "limited-memory"});
  if (k.nlp().step_s() > 0 && k.nlp().horizon_s() / k.nlp().step_s() > 400.5)
    c.fail("nlp.horizon_s", "is more than 400 steps of nlp.step_s (NlpSolution's bound)");
  c.throw_if_any();
}

void validate(const config::RecorderConfig& r, const ConfigSource* src) {
  Checker c(r, src);
  check_runtime(c, "");
  c.positive("chunk_period_s").one_of("compression", {"zstd", "lz4", "none"});
  c.throw_if_any();
}

void validate(const config::ForceEstimatorConfig& f, const ConfigSource* src) {
  Checker c(f, src);
  check_runtime(c, "");
  c.non_negative("bias_window_s").in_range("butterworth_order", 1, 8).positive("sample_hz")
      .in_range("cutoff_hz", 1e-6, 0.499 * f.sample_hz()).count("notch_hz", 0, 4)
      .in_range("notch_hz", 1e-6, 0.499 * f.sample_hz()).positive("notch_q")
      .finite("contact_on_n").finite("contact_off_n").in_range("onset_lookback_s", 0.0, 0.5);
  check_arm(c, "arm");
  if (!(f.contact_off_n() < f.contact_on_n())) c.fail("contact_off_n", "must be below contact_on_n (hysteresis)");
  c.throw_if_any();
}

void validate(const config::RlsConfig& r, const ConfigSource* src) {
  Checker c(r, src);
  check_runtime(c, "");
  c.in_range("forgetting", 1e-3, 1.0).positive("covariance_max").positive("covariance_init")
      .count("theta0", 5, 5).finite("theta0").non_negative("min_speed_rad_s")
      .in_range("derivative_cutoff_hz", 1e-3, 0.499 / r.runtime().control_period_s()).positive("publish_period_s")
      .count("torque_noise_nm", 2, 2).positive("torque_noise_nm").non_negative("actuator_bandwidth_hz")
      .in_range("holdoff_s", 0.0, 10.0).non_negative("covariance_min_eig")
      .non_negative("min_accel_rad_s2");
  c.throw_if_any();
}

void validate(const config::LaunchFile& l, const ConfigSource* src) {
  Checker c(l, src);
  c.in_range("dds.domain_id", 0, 230).positive("timeout_s").count("component", 1, 64);
  for (int i = 0; i < l.component_size(); ++i)
    if (l.component(i).kind().empty()) c.fail("component", "number " + std::to_string(i) + " has no kind");
  c.throw_if_any();
}

}  // namespace foresight
