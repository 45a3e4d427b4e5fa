// Unit facts of the controllers: every kind is built, respects its torque limits, and the improved
// law's reference capping.
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "config.h"
#include "mpc/controller.h"
#include "mpc/controller_config.h"
#include "mpc/empi.h"
#include "planner/trajectory.h"

namespace foresight::mpc {
namespace {

const char* const kKinds[] = {"stiffness", "impedance", "hybrid", "reduced", "empi", "empi-thesis", "pi", "joint-sd", "bfgs", "nlp"};

TEST(Controllers, EveryKindIsBuiltAndNamed) {
  for (const char* k : kKinds) {
    config::ControllerConfig c = default_controller(k);
    validate(c, nullptr);
    auto ctrl = make_controller(c);
    ASSERT_TRUE(ctrl) << k;
    EXPECT_STREQ(ctrl->name(), k);
  }
  EXPECT_THROW(make_controller(default_controller("no-such-kind")), std::invalid_argument);
}

// One table of kinds: the configuration check accepts exactly what the factory builds (the test's
// list above included), and refuses a kind the factory would throw on (`nlp` is not a loop
// controller yet).
TEST(Controllers, TheCheckAcceptsExactlyTheKindsTheFactoryBuilds) {
  ASSERT_EQ(controller_kinds().size(), std::size(kKinds));
  for (const auto& k : controller_kinds()) {
    EXPECT_NE(std::string(k.help), "") << k.name;
    config::ControllerConfig c = default_controller(k.name);
    EXPECT_NO_THROW(validate(c, nullptr)) << k.name;
    auto ctrl = make_controller(c);
    ASSERT_TRUE(ctrl) << k.name;
    EXPECT_STREQ(ctrl->name(), k.name);
  }
  for (const char* k : {"no-such-kind", "empi2"}) {
    const config::ControllerConfig c = default_controller(k);
    EXPECT_THROW(validate(c, nullptr), ConfigError) << k;
    EXPECT_THROW(make_controller(c), std::invalid_argument) << k;
  }
}

// The dither takes one amplitude per joint or none; a lone amplitude, a negative one or a
// negative approach speed is refused with the field named.
TEST(Controllers, TheCheckRefusesAMalformedDitherOrApproach) {
  config::ControllerConfig c = default_controller("empi");
  c.mutable_empi()->add_dither_nm(22.0);
  try {
    validate(c, nullptr);
    ADD_FAILURE() << "one dither amplitude accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("empi.dither_nm"), std::string::npos) << e.what();
  }
  c.mutable_empi()->add_dither_nm(-1.0);
  EXPECT_THROW(validate(c, nullptr), ConfigError);
  c.mutable_empi()->set_dither_nm(1, 0.0);
  EXPECT_NO_THROW(validate(c, nullptr));
  c.mutable_empi()->set_approach_speed_m_s(-0.01);
  EXPECT_THROW(validate(c, nullptr), ConfigError);
}

// Gains a real arm's controller can have, and a model arm it can be: kp 1e308 and a 1e308 m link
// (which ran to "complete" with NaN status and zero torque) are refused, naming the field.
TEST(Controllers, TheCheckRefusesAbsurdGainsAndModels) {
  config::ControllerConfig c = default_controller("stiffness");
  c.mutable_stiffness()->set_kp_n_m(0, 1e308);
  try {
    validate(c, nullptr);
    ADD_FAILURE() << "kp 1e308 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness.kp_n_m"), std::string::npos) << e.what();
  }
  config::ControllerConfig m = default_controller("empi");
  m.mutable_model()->mutable_arm()->set_l2_m(1e308);
  EXPECT_THROW(validate(m, nullptr), ConfigError);
  EXPECT_NO_THROW(validate(default_controller("empi"), nullptr));
}

// A reference 10 cm away, running away at 1.4 m/s, asks for more than the amplifiers give: every
// command stays inside the limits.
TEST(Controllers, RespectTheTorqueLimits) {
  std::vector<RefSample> ref(161);
  for (auto& r : ref) {
    r.pos_m = Vec2(0.20, 0.15);
    r.vel_m_s = Vec2(-1.0, 1.0);
    r.force_n = 0.0;
  }
  for (const char* k : kKinds) {
    config::ControllerConfig c = default_controller(k);
    auto ctrl = make_controller(c);
    const plant::ArmParams arm = model_params(c);
    Vec2 q;
    ASSERT_TRUE(plant::inverse_kinematics(arm, Vec2(0.30, 0.05), &q));
    ControllerInput in;
    in.q_rad = q;
    in.qd_rad_s = Vec2(0.5, -0.8);
    in.force_valid = true;
    in.ref = ref.data();
    in.ref_count = 161;
    in.ref_period_s = 0.0005;
    ControllerOutput out;
    for (int s = 0; s < 5; ++s) {
      ctrl->step(in, &out);
      EXPECT_LE(std::abs(out.tau_nm[0]), c.torque_limit_nm(0) + 1e-12) << k;
      EXPECT_LE(std::abs(out.tau_nm[1]), c.torque_limit_nm(1) + 1e-12) << k;
      EXPECT_TRUE(std::isfinite(out.tau_nm[0]) && std::isfinite(out.tau_nm[1])) << k;
    }
  }
}

TEST(ReferenceCapping, CapsAtTheDepthTheForceNeeds) {
  WallModel w;  // wall 0.40, R 0.01, K 5e4
  RefSample r;
  r.pos_m = Vec2(0.395, -0.05);
  r.vel_m_s = Vec2(0.095, 0.0);
  r.force_n = 10.0;
  const RefSample c = capped_reference(w, r, 0.5, 0.0);
  EXPECT_NEAR(c.pos_m[0], 0.39 + 10.0 / 5e4, 1e-12);
  EXPECT_EQ(c.vel_m_s[0], 0.0);
  EXPECT_EQ(c.pos_m[1], -0.05);
  EXPECT_EQ(c.force_n, 10.0);
  // Into the wall with no force: a light touch (the preload) at its depth.
  r.force_n = 0.0;
  const RefSample t = capped_reference(w, r, 0.5, 0.0);
  EXPECT_NEAR(t.force_n, 0.5, 1e-12);
  EXPECT_NEAR(t.pos_m[0], 0.39 + 0.5 / 5e4, 1e-12);
  // In free space nothing changes.
  r.pos_m = Vec2(0.30, 0.1);
  const RefSample f = capped_reference(w, r, 0.5, 0.0);
  EXPECT_EQ(f.pos_m, r.pos_m);
  EXPECT_EQ(f.vel_m_s, r.vel_m_s);
  EXPECT_EQ(f.force_n, 0.0);
}

// No force measured with the ball 1 mm beyond the believed wall: the wall is at least where the
// ball is (no contact detector involved).
TEST(WallEstimate, IsAtLeastWhereTheBallIsWithNoForce) {
  config::ControllerConfig c = default_controller("empi");
  EmpiController ctrl(c, EmpiController::Mode::kImproved);
  const plant::ArmParams arm = model_params(c);
  std::vector<RefSample> ref(161);
  for (auto& r : ref) r.pos_m = Vec2(0.391, -0.05);
  Vec2 q;
  ASSERT_TRUE(plant::inverse_kinematics(arm, Vec2(0.391, -0.05), &q));
  ControllerInput in;
  in.q_rad = q;
  in.force_valid = true;
  in.force_n = Vec2(0.0, 0.0);
  in.ref = ref.data();
  in.ref_count = 161;
  in.ref_period_s = 0.0005;
  ControllerOutput out;
  ctrl.step(in, &out);
  EXPECT_NEAR(out.wall_x_m, 0.401, 1e-4);
}

// One law, no contact modes (issue 13): `empi` never reads the force estimator's contact decision.
// Two runs of the same inputs, one with the decision flipping at random, command bit-identical
// torques; the extent of contact χ moves only as the measured force moves it, continuously.
TEST(EmpiLaw, DoesNotReadTheContactDetector) {
  config::ControllerConfig c = default_controller("empi");
  EmpiController a(c, EmpiController::Mode::kImproved), b(c, EmpiController::Mode::kImproved);
  const plant::ArmParams arm = model_params(c);
  std::vector<RefSample> ref(161);
  for (auto& r : ref) {
    r.pos_m = Vec2(0.395, -0.05);
    r.force_n = 10.0;
  }
  Vec2 q;
  ASSERT_TRUE(plant::inverse_kinematics(arm, Vec2(0.3902, -0.05), &q));
  ControllerInput in;
  in.q_rad = q;
  in.force_valid = true;
  in.ref = ref.data();
  in.ref_count = 161;
  in.ref_period_s = 0.0005;
  double chi_prev = 0.0;
  for (int k = 0; k < 200; ++k) {
    in.force_n = Vec2(10.0 * std::min(1.0, k / 100.0) * (k >= 150 && k < 160 ? 0.0 : 1.0), 0.0);
    ControllerInput flipped = in;
    flipped.in_contact = (k * 7919) % 3 == 0;
    flipped.contact_event = (k * 104729) % 5 == 0;
    flipped.onset_tip_m = Vec2(0.3 + 1e-4 * k, 0.0);
    ControllerOutput oa, ob;
    a.step(in, &oa);
    b.step(flipped, &ob);
    ASSERT_EQ(oa.tau_nm, ob.tau_nm) << "step " << k;
    ASSERT_EQ(oa.wall_x_m, ob.wall_x_m) << "step " << k;
    // χ: its target is the force over 1 N; it follows a rise at once and falls by at most
    // 1 − exp(−1 ms / 0.05 s) of itself per step.
    const double chi = a.contact_extent();
    EXPECT_GE(chi, chi_prev * std::exp(-0.001 / 0.05) - 1e-12) << "step " << k;
    EXPECT_LE(chi, 1.0);
    chi_prev = chi;
  }
  EXPECT_GT(chi_prev, 0.9);
}

// The raw-force path: `empi` refuses to start without the filtered force, with a message that says
// why; with it, and for every other kind, the inputs pass.
TEST(EmpiLaw, RefusesTheRawForce) {
  const config::ControllerConfig e = default_controller("empi");
  try {
    check_inputs(e, false);
    ADD_FAILURE() << "empi on the raw force was accepted";
  } catch (const std::invalid_argument& x) {
    EXPECT_NE(std::string(x.what()).find("use_filtered_force"), std::string::npos) << x.what();
  }
  EXPECT_NO_THROW(check_inputs(e, true));
  for (const char* k : kKinds) {
    if (std::string(k) == "empi") continue;
    EXPECT_NO_THROW(check_inputs(default_controller(k), false)) << k;
  }
}

// Settings that say what they are: the printed default of every EMPI kind is what the law uses.
// The text `foresight config --print-default controller` prints, read back, gives the parameters
// the law is built with; each is the value the law used before any default was written out
// (when 0 stood for it), so the defaults changed no run.
TEST(EmpiParams, ThePrintedDefaultIsTheValueInForce) {
  for (const char* kind : {"empi", "empi-thesis", "pi"}) {
    const config::ControllerConfig c = default_controller(kind);
    EXPECT_NO_THROW(validate(c, nullptr)) << kind;
    const std::string text = to_text(c);
    EXPECT_NE(text.find("approach_decel_m_s2: 10\n"), std::string::npos) << kind << ":\n" << text;
    config::ControllerConfig printed;
    merge_text(kind, text, &printed);
    const EmpiMode mode = std::string(kind) == "empi" ? EmpiMode::kImproved
                          : std::string(kind) == "pi" ? EmpiMode::kPredictiveImpedance
                                                      : EmpiMode::kThesis;
    const EmpiParams p = empi_params(printed, mode);
    const auto& e = printed.empi();
    EXPECT_EQ(p.period_s, 0.001) << kind;
    EXPECT_EQ(p.approach_decel_m_s2, 10.0) << kind;
    EXPECT_EQ(p.approach_decel_m_s2, e.approach_decel_m_s2()) << kind;
    EXPECT_EQ(p.friction_band_rad_s, 0.01) << kind;
    EXPECT_EQ(p.contact_force_n, 1.0) << kind;
    EXPECT_EQ(p.contact_force_n, e.contact_force_n()) << kind;
    EXPECT_EQ(p.release_decay, std::exp(-0.001 / 0.05)) << kind;
    EXPECT_EQ(e.contact_release_s(), 0.05) << kind;
    EXPECT_EQ(e.force_lag_s(), 0.012) << kind;
    EXPECT_EQ(p.lag_steps, 12) << kind;
    EXPECT_EQ(p.seek_ramp_m, 1e-4) << kind;
    EXPECT_EQ(p.wall_reset_sigma_m, 6e-4) << kind;
    EXPECT_EQ(p.static_ratio, 1.0) << kind;
    EXPECT_EQ(p.stick_band_rad_s, 0.002) << kind;
    EXPECT_EQ(p.steps, 40) << kind;
    EXPECT_EQ(p.period_steps, 2) << kind;
    EXPECT_EQ(p.wall_estimator.delay_s, e.stiffness_delay_s()) << kind;
    EXPECT_EQ(p.wall_estimator.delay_s, 0.012) << kind;
    EXPECT_EQ(p.wall_estimator.period_s, 0.001) << kind;
    EXPECT_EQ(p.wall_estimator.forgetting, e.stiffness_forgetting()) << kind;
    EXPECT_EQ(p.wall_estimator.wall_sigma_m, e.wall_sigma_m()) << kind;
    EXPECT_EQ(p.wall_estimator.stiffness_sigma, e.stiffness_sigma()) << kind;
    EXPECT_EQ(p.tolerance, e.tolerance()) << kind;
    EXPECT_EQ(p.predicted_band_rad_s, e.predicted_band_rad_s()) << kind;
    EXPECT_EQ(p.surface_band_m_s, e.surface_band_m_s()) << kind;
    if (mode == EmpiMode::kImproved) {
      EXPECT_EQ(e.force_rise_s(), 0.03);
      EXPECT_EQ(p.rise_w, 1.0 / 0.03);
      EXPECT_EQ(p.tolerance, 1e-4);
      EXPECT_EQ(p.predicted_band_rad_s, 0.001);
      EXPECT_EQ(p.surface_band_m_s, 2e-4);
      EXPECT_EQ(p.wall_estimator.forgetting, 1.0);
      EXPECT_EQ(p.wall_estimator.wall_sigma_m, 2e-5);
      EXPECT_EQ(p.wall_estimator.stiffness_sigma, 4.0);
      EXPECT_EQ(p.preload_n, 1.0);
      EXPECT_EQ(p.seek_speed_m_s, 0.011);
    } else {
      // The thesis's law and `pi` have none of empi's additions, whatever the configuration says.
      EXPECT_EQ(p.rise_w, 0.0) << kind;
      EXPECT_EQ(p.preload_n, 0.0) << kind;
      EXPECT_EQ(p.seek_speed_m_s, 0.0) << kind;
      EXPECT_EQ(p.tolerance, 1e-6) << kind;
      EXPECT_EQ(p.predicted_band_rad_s, 0.01) << kind;
      EXPECT_EQ(p.surface_band_m_s, 0.002) << kind;
      // The estimator's settings as WallEstimatorParams has them (the `nlp` kind reads them too).
      const WallEstimatorParams w;
      EXPECT_EQ(p.wall_estimator.delay_s, w.delay_s) << kind;
      EXPECT_EQ(p.wall_estimator.forgetting, w.forgetting) << kind;
      EXPECT_EQ(p.wall_estimator.wall_sigma_m, w.wall_sigma_m) << kind;
      EXPECT_EQ(p.wall_estimator.stiffness_sigma, w.stiffness_sigma) << kind;
    }
    EXPECT_EQ(p.reevaluate, mode == EmpiMode::kPredictiveImpedance) << kind;
  }
  // `--print-default controller` prints the default of the stiffness kind: its EMPI block too.
  EXPECT_NE(to_text(default_controller()).find("approach_decel_m_s2: 10\n"), std::string::npos);
}

// Where 0 once stood for a default, 0 is refused with the field named (and so is a negative
// value); where 0 is a setting it is accepted and does what its comment says.
TEST(EmpiParams, TheCheckRefusesZeroWhereTheLawNeedsAValue) {
  using Setter = void (config::EmpiConfig::*)(double);
  const std::pair<const char*, Setter> needed[] = {
      {"empi.tolerance", &config::EmpiConfig::set_tolerance},
      {"empi.friction_band_rad_s", &config::EmpiConfig::set_friction_band_rad_s},
      {"empi.predicted_band_rad_s", &config::EmpiConfig::set_predicted_band_rad_s},
      {"empi.static_friction_ratio", &config::EmpiConfig::set_static_friction_ratio},
      {"empi.stick_band_rad_s", &config::EmpiConfig::set_stick_band_rad_s},
      {"empi.surface_band_m_s", &config::EmpiConfig::set_surface_band_m_s},
      {"empi.contact_force_n", &config::EmpiConfig::set_contact_force_n},
      {"empi.contact_release_s", &config::EmpiConfig::set_contact_release_s},
      {"empi.wall_reset_sigma_m", &config::EmpiConfig::set_wall_reset_sigma_m},
      {"empi.seek_ramp_m", &config::EmpiConfig::set_seek_ramp_m},
      {"empi.approach_decel_m_s2", &config::EmpiConfig::set_approach_decel_m_s2},
      {"empi.stiffness_delay_s", &config::EmpiConfig::set_stiffness_delay_s},
      {"empi.stiffness_forgetting", &config::EmpiConfig::set_stiffness_forgetting},
      {"empi.wall_sigma_m", &config::EmpiConfig::set_wall_sigma_m},
      {"empi.stiffness_sigma", &config::EmpiConfig::set_stiffness_sigma},
  };
  for (const char* kind : {"empi", "pi"}) {
    for (const auto& [path, set] : needed) {
      for (double v : {0.0, -1.0}) {
        config::ControllerConfig c = default_controller(kind);
        (c.mutable_empi()->*set)(v);
        try {
          validate(c, nullptr);
          ADD_FAILURE() << kind << ": " << path << " = " << v << " accepted";
        } catch (const ConfigError& x) {
          EXPECT_NE(std::string(x.what()).find(std::string("'") + path + "'"), std::string::npos) << x.what();
          if (v == 0) {
            EXPECT_NE(std::string(x.what()).find("no longer stands for a default"), std::string::npos) << x.what();
          }
        }
      }
    }
  }
  config::ControllerConfig b = default_controller("bfgs");
  b.mutable_bfgs()->set_tolerance(0.0);
  EXPECT_THROW(validate(b, nullptr), ConfigError);
  config::ControllerConfig n = default_controller("nlp");
  n.mutable_nlp()->set_warm_mu_init(0.0);
  EXPECT_THROW(validate(n, nullptr), ConfigError);
  // Settings where 0 is a setting: no prefilter, the force integral on the request now.
  for (double rise : {0.0, -1.0}) {
    config::ControllerConfig c = default_controller("empi");
    c.mutable_empi()->set_force_rise_s(rise);
    c.mutable_empi()->set_force_lag_s(0.0);
    EXPECT_NO_THROW(validate(c, nullptr)) << rise;
    const EmpiParams p = empi_params(c, EmpiMode::kImproved);
    EXPECT_EQ(p.rise_w, 0.0) << rise;
    EXPECT_EQ(p.lag_steps, 0) << rise;
  }
  config::ControllerConfig c = default_controller("empi");
  c.mutable_empi()->set_force_lag_s(-0.001);
  EXPECT_THROW(validate(c, nullptr), ConfigError);
}

// reset() gives back the start of a run: the same inputs after a reset command bit for bit what
// they commanded the first time (every changing value is in the state reset() restores).
TEST(EmpiLaw, ResetGivesBackTheStartOfARun) {
  for (const char* kind : {"empi", "empi-thesis", "pi"}) {
    const config::ControllerConfig c = default_controller(kind);
    auto ctrl = make_controller(c);
    const plant::ArmParams arm = model_params(c);
    std::vector<RefSample> ref(161);
    for (auto& r : ref) {
      r.pos_m = Vec2(0.395, -0.05);
      r.force_n = 10.0;
    }
    Vec2 q;
    ASSERT_TRUE(plant::inverse_kinematics(arm, Vec2(0.3902, -0.05), &q));
    ControllerInput in;
    in.force_valid = true;
    in.ref = ref.data();
    in.ref_count = 161;
    in.ref_period_s = 0.0005;
    std::vector<ControllerOutput> first;
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = 0; k < 150; ++k) {
        in.q_rad = q + Vec2(1e-5 * k, -2e-5 * k);
        in.qd_rad_s = Vec2(0.01, -0.02);
        in.force_n = Vec2(10.0 * std::min(1.0, k / 50.0), 0.0);
        ControllerOutput out;
        ctrl->step(in, &out);
        if (pass == 0) {
          first.push_back(out);
        } else {
          ASSERT_EQ(out.tau_nm, first[static_cast<size_t>(k)].tau_nm) << kind << " step " << k;
          ASSERT_EQ(out.cost, first[static_cast<size_t>(k)].cost) << kind << " step " << k;
          ASSERT_EQ(out.wall_x_m, first[static_cast<size_t>(k)].wall_x_m) << kind << " step " << k;
          ASSERT_EQ(out.stiffness_n_m, first[static_cast<size_t>(k)].stiffness_n_m) << kind << " step " << k;
          ASSERT_EQ(out.clamped, first[static_cast<size_t>(k)].clamped) << kind << " step " << k;
        }
      }
      ctrl->reset();
    }
  }
}

}  // namespace
}  // namespace foresight::mpc
