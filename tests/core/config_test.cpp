// Configuration loading: defaults merge, lists replace, errors point at file:line:col and field.
#include <gtest/gtest.h>

#include "config.h"
#include "cyclone.h"
#include "plant/plant_config.h"

namespace foresight {
namespace {

TEST(Config, FileOverridesScalarsAndReplacesLists) {
  config::PlantConfig p = default_plant();
  merge_text("t.textproto", "environment { stiffness_n_m: 2e5 }\nfriction { kinetic_nm: [1, 0.5] static_nm: [2, 1] }\n", &p);
  EXPECT_DOUBLE_EQ(p.environment().stiffness_n_m(), 2e5);
  EXPECT_DOUBLE_EQ(p.environment().wall_x_m(), 0.40);  // untouched default survives
  ASSERT_EQ(p.friction().kinetic_nm_size(), 2);        // replaced, not appended
  EXPECT_DOUBLE_EQ(p.friction().kinetic_nm(0), 1.0);
  EXPECT_NO_THROW(validate(p, nullptr));
}

TEST(Config, ZeroInFileOverridesNonZeroDefault) {
  config::PlantConfig p = default_plant();
  merge_text("t.textproto", "force_sensor { noise_n: 0 }\n", &p);
  EXPECT_EQ(p.force_sensor().noise_n(), 0.0);
}

TEST(Config, RangeErrorNamesFileLineColumnAndField) {
  config::PlantConfig p = default_plant();
  ConfigSource src("bad.textproto", "\n\nenvironment {\n  stiffness_n_m: -5\n}\n");
  merge_text(src.file(), src.text(), &p, &src);
  try {
    validate(p, &src);
    FAIL() << "a negative stiffness was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.textproto:4:"), std::string::npos) << m;
    EXPECT_NE(m.find("environment.stiffness_n_m"), std::string::npos) << m;
    EXPECT_NE(m.find("-5"), std::string::npos) << m;
  }
}

TEST(Config, SyntaxErrorNamesLine) {
  config::PlantConfig p = default_plant();
  try {
    merge_text("syn.textproto", "environment {\n  stifness_n_m: 5\n}\n", &p);
    FAIL() << "an unknown field was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("syn.textproto:2:"), std::string::npos) << e.what();
  }
}

TEST(Config, PrintedDefaultParsesBackToTheSame) {
  const config::PlantConfig p = default_plant();
  config::PlantConfig q = default_plant();
  merge_text("printed", to_text(p), &q);
  EXPECT_EQ(to_text(p), to_text(q));
}

TEST(Config, ControlPeriodMustBeWholeStepsOfTheIntegrator) {
  config::PlantConfig p = default_plant();
  p.mutable_integrator()->set_step_s(0.0003);
  EXPECT_THROW(validate(p, nullptr), ConfigError);
}

TEST(Cyclone, DefaultStaysOnLoopbackWithoutMulticast) {
  config::DdsConfig d;
  const std::string x = cyclone_xml(d);
  EXPECT_NE(x.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
  EXPECT_NE(x.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(x.find("<Peer Address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_TRUE(is_loopback_only(d));
  d.add_interfaces("eth0");
  EXPECT_FALSE(is_loopback_only(d));
}

}  // namespace
}  // namespace foresight
