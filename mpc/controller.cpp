#include "controller.h"

#include "nlp_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "baselines.h"
#include "empi.h"
#include "joint_mpc.h"
#include "stiffness.h"

namespace foresight::mpc {

plant::ArmParams model_params(const config::ControllerConfig& c) {
  const auto& th = c.model().theta();
  return plant::arm_params(c.model().arm(), th[0], th[1], th[2]);
}

bool clamp_torque(const Vec2& limit_nm, Vec2* tau) {
  bool hit = false;
  for (int i = 0; i < 2; ++i) {
    const double l = limit_nm[i];
    if ((*tau)[i] > l) {
      (*tau)[i] = l;
      hit = true;
    } else if ((*tau)[i] < -l) {
      (*tau)[i] = -l;
      hit = true;
    }
  }
  return hit;
}

RefSample reference_at(const ControllerInput& in, double dt_s) {
  if (in.ref_count <= 0 || in.ref == nullptr) return {};
  if (in.ref_count == 1 || in.ref_period_s <= 0 || dt_s <= 0) return in.ref[0];
  const double u = dt_s / in.ref_period_s;
  const int i = static_cast<int>(std::floor(u));
  if (i >= in.ref_count - 1) return in.ref[in.ref_count - 1];
  const double a = u - i;
  const RefSample& r0 = in.ref[i];
  const RefSample& r1 = in.ref[i + 1];
  RefSample r;
  r.pos_m = (1 - a) * r0.pos_m + a * r1.pos_m;
  r.vel_m_s = (1 - a) * r0.vel_m_s + a * r1.vel_m_s;
  r.force_n = (1 - a) * r0.force_n + a * r1.force_n;
  return r;
}

namespace {

template <typename C, auto... Args>
std::unique_ptr<Controller> make(const config::ControllerConfig& c) {
  return std::make_unique<C>(c, Args...);
}

using Empi = EmpiController::Mode;
using Law = SwitchingController::Law;

// The table of controller kinds: the configuration check, the factory and the help texts read it.
const ControllerKind kKinds[] = {
    {"stiffness", make<StiffnessController>, "stiffness control, eq 3.17 (Cartesian PD + friction compensation)"},
    {"impedance", make<SwitchingController, Law::kImpedance>, "impedance control switching to force control in contact, eq 3.26-3.30"},
    {"hybrid", make<SwitchingController, Law::kHybrid>, "hybrid position/force control (Raibert-Craig selection matrix)"},
    {"reduced", make<SwitchingController, Law::kReduced>, "reduced-order constrained control in contact, eq 3.38"},
    {"empi", make<EmpiController, Empi::kImproved>, "extended model predictive impedance, improved law (mpc/empi.h)"},
    {"empi-thesis", make<EmpiController, Empi::kThesis>, "extended model predictive impedance, the thesis's literal law"},
    {"pi", make<EmpiController, Empi::kPredictiveImpedance>, "predictive impedance (M_x(q) re-evaluated along the prediction)"},
    {"joint-sd", make<JointSearchController>, "joint-space search-direction MPC, eq 5.47-5.50"},
    {"bfgs", make<BfgsController>, "joint-space mean-level MPC by BFGS, Algorithm 5.2"},
    {"nlp", make_nlp_controller, "the full-horizon NLP of eq 5.34-5.36 (Ipopt) in the loop, re-solved every nlp.resolve_steps"},
};

}  // namespace

std::span<const ControllerKind> controller_kinds() { return kKinds; }

std::vector<std::string> controller_kind_names() {
  std::vector<std::string> names;
  for (const auto& k : kKinds) names.emplace_back(k.name);
  return names;
}

std::string controller_kinds_help(const std::string& indent) {
  std::string out;
  for (const auto& k : kKinds) out += indent + k.name + ": " + k.help + "\n";
  return out;
}

std::unique_ptr<Controller> make_controller(const config::ControllerConfig& c) {
  for (const auto& k : kKinds)
    if (c.kind() == k.name) return k.make(c);
  throw std::invalid_argument("controller kind '" + c.kind() + "' is not built in");
}

}  // namespace foresight::mpc
