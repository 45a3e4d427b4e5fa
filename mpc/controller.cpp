#include "controller.h"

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

std::unique_ptr<Controller> make_controller(const config::ControllerConfig& c) {
  const std::string& k = c.kind();
  if (k == "stiffness") return std::make_unique<StiffnessController>(c);
  if (k == "empi-thesis") return std::make_unique<EmpiController>(c, EmpiController::Mode::kThesis);
  if (k == "pi") return std::make_unique<EmpiController>(c, EmpiController::Mode::kPredictiveImpedance);
  if (k == "empi") return std::make_unique<EmpiController>(c, EmpiController::Mode::kImproved);
  if (k == "joint-sd") return std::make_unique<JointSearchController>(c);
  if (k == "bfgs") return std::make_unique<BfgsController>(c);
  if (k == "impedance") return std::make_unique<SwitchingController>(c, SwitchingController::Law::kImpedance);
  if (k == "hybrid") return std::make_unique<SwitchingController>(c, SwitchingController::Law::kHybrid);
  if (k == "reduced") return std::make_unique<SwitchingController>(c, SwitchingController::Law::kReduced);
  throw std::invalid_argument("controller kind '" + c.kind() + "' is not built in");
}

}  // namespace foresight::mpc
