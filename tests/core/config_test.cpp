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

// Refused at the parse, with where: a singular field given twice (protobuf's own parser lets it
// pass when the first value is the field's default), and an enum number its enum does not name.
TEST(Config, RefusesAFieldGivenTwiceAndAnUnknownEnumValue) {
  for (const char* text : {"environment {\n  stiffness_n_m: 0\n  stiffness_n_m: 2e5\n}\n",
                           "environment {\n  stiffness_n_m: 1e5\n  stiffness_n_m: 2e5\n}\n"}) {
    config::PlantConfig p = default_plant();
    try {
      merge_text("dup.textproto", text, &p);
      FAIL() << "a duplicated field was accepted: " << text;
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("dup.textproto:3:"), std::string::npos) << m;  // where it is named again
      EXPECT_NE(m.find("stiffness_n_m"), std::string::npos) << m;
    }
  }
  config::PlantConfig p = default_plant();
  try {
    merge_text("enum.textproto", "\nfriction {\n  model: 12\n}\n", &p);
    FAIL() << "friction.model 12 was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("enum.textproto:3:"), std::string::npos) << m;
    EXPECT_NE(m.find("friction.model"), std::string::npos) << m;
    EXPECT_NE(m.find("12"), std::string::npos) << m;
  }
  // Repeated fields, the same name in two messages and a list of messages are not duplicates.
  config::LaunchFile l;
  EXPECT_NO_THROW(merge_text("list.textproto", "component: [{ name: \"a\" args: [\"x\", \"y\"] }, { name: \"b\" }]\ntimeout_s: 5\n", &l));
  config::PlantConfig q = default_plant();
  EXPECT_NO_THROW(merge_text("ok.textproto", "friction { kinetic_nm: 1 kinetic_nm: 2 }\nenvironment { mu_kinetic: 0.1 }\n"
                             "force_sensor { noise_n: 0.1 }\n", &q));
}

// Physical quantities have the ranges physics allows: a 1e308 m link, a run of 1e9 s.
TEST(Config, RefusesAbsurdLengthsAndDurations) {
  config::PlantConfig p = default_plant();
  ConfigSource src("arm.textproto", "arm {\n  l2_m: 1e308\n}\n");
  merge_text(src.file(), src.text(), &p, &src);
  try {
    validate(p, &src);
    FAIL() << "a 1e308 m link was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.textproto:2:"), std::string::npos) << e.what();
  }
  config::PlantConfig q = default_plant();
  ConfigSource src2("long.textproto", "runtime {\n  duration_s: 1e9\n}\n");
  merge_text(src2.file(), src2.text(), &q, &src2);
  EXPECT_THROW(validate(q, &src2), ConfigError);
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

TEST(Config, SplitFieldsKeepsEachTopLevelFieldInPlaceInOneOfTheTwoTexts) {
  const std::string text = "runtime { duration_s: 2 }\n  listen_port: 21001 # the gateway's\n"
                           "robot_address: \"127.0.0.1:21000\", arm {\n  l1_m: 0.2 }\n";
  const auto [plant, gateway] = split_fields(text, [](const std::string& n) { return n == "runtime" || n == "arm"; });
  ASSERT_EQ(plant.size(), text.size());
  ASSERT_EQ(gateway.size(), text.size());
  EXPECT_EQ(plant, "runtime { duration_s: 2 }\n" + std::string(21, ' ') + "# the gateway's\n" + std::string(34, ' ') +
                       "arm {\n  l1_m: 0.2 }\n");
  EXPECT_EQ(gateway, std::string(25, ' ') + "\n  listen_port: 21001 # the gateway's\n" +
                         "robot_address: \"127.0.0.1:21000\"," + std::string(6, ' ') + "\n" + std::string(13, ' ') + "\n");
  // Both halves parse where they stand: an error in one names its line and column in the whole.
  config::PlantConfig p = default_plant();
  merge_text("--plant-set", plant, &p);
  EXPECT_EQ(p.runtime().duration_s(), 2.0);
  try {
    config::PlantConfig q = default_plant();
    merge_text("--plant-set", gateway, &q);
    FAIL() << "the gateway's fields were taken by the plant";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--plant-set:2:"), std::string::npos) << e.what();
  }
  // Text that does not scan goes to the first text from there on, for its parser to refuse.
  const auto [bad, rest] = split_fields("listen_port: 1 {{", [](const std::string&) { return false; });
  EXPECT_EQ(bad, "               {{");
  EXPECT_EQ(rest, "listen_port: 1   ");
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
