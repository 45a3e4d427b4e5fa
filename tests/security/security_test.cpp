// DDS Security on (issue 11): the loop runs and records with every component authenticated and
// every topic encrypted, and gives the unsecured run's commands bit for bit; a participant without
// a valid identity, or with one not permitted, can neither read the joint state nor command torque.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <vector>
#include <fstream>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;
using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;
const std::string kProbe = SECURITY_PROBE_BIN;

TEST(Security, TheLoopRunsSecuredAndNoOutsiderReadsStateOrCommandsTorque) {
  const fs::path d = fs::temp_directory_path() / ("foresight_security_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  ASSERT_EQ(sh(kBin + " security init " + (d / "keys").string() + " --identity intruder"), 0);
  // A second init into the same folder is refused (it would replace the authority under running components).
  std::string log;
  EXPECT_NE(sh(kBin + " security init " + (d / "keys").string(), &log), 0);
  EXPECT_NE(log.find("already there"), std::string::npos) << log;

  // Four seconds of the thesis scenario, secured, recorded, on a domain the probes can name.
  const std::string opts = " --scenario thesis --quiet --plant-set 'runtime { duration_s: 4 }'";
  ASSERT_EQ(sh(kBin + " run" + opts + " --domain 78 --security " + (d / "keys").string() + " --out " + (d / "sec").string() +
               " > " + (d / "sec.log").string() + " 2>&1 & echo $! > " + (d / "pid").string()),
            0);
  usleep(1500000);  // the run's participants are up
  std::string plain, intruder, planner;
  sh(kProbe + " --domain 78 --seconds 3", &plain);
  sh(kProbe + " --domain 78 --seconds 2 --security " + (d / "keys").string() + " --identity intruder", &intruder);
  sh(kProbe + " --domain 78 --seconds 1 --security " + (d / "keys").string() + " --identity planner", &planner);
  const std::string pid = std::to_string(std::stoi(slurp(d / "pid")));
  for (int i = 0; i < 600 && sh("kill -0 " + pid + " 2>/dev/null") == 0; ++i) usleep(100000);

  // No identity: it joins nothing, sees no state, and no reader matches its commands.
  EXPECT_NE(plain.find("reader: 0 samples"), std::string::npos) << plain;
  EXPECT_NE(plain.find("writer: matched 0 readers"), std::string::npos) << plain;
  // A valid identity granted nothing but Health: neither endpoint may be made.
  EXPECT_NE(intruder.find("reader: refused"), std::string::npos) << intruder;
  EXPECT_NE(intruder.find("writer: refused"), std::string::npos) << intruder;
  // The planner reads the state, but only the controller may write torque commands.
  EXPECT_EQ(planner.find("reader: refused"), std::string::npos) << planner;
  EXPECT_NE(planner.find("writer: refused"), std::string::npos) << planner;

  const std::string m = slurp(d / "sec" / "measures.json");
  EXPECT_NE(m.find("\"complete\": true"), std::string::npos) << m << slurp(d / "sec.log");
  ASSERT_TRUE(fs::exists(d / "sec" / "run.mcap")) << slurp(d / "sec.log");
  std::string info;
  EXPECT_EQ(sh(kBin + " info " + (d / "sec" / "run.mcap").string(), &info), 0) << info;
  EXPECT_NE(info.find("joint_torque_command"), std::string::npos) << info;

  // Security changes who may talk, never what is said: the unsecured run's commands, bit for bit.
  // Beside that run the same probe does read the state (the control of the "0 samples" above).
  ASSERT_EQ(sh(kBin + " run" + opts + " --no-record --domain 78 --out " + (d / "plain").string() + " > " +
               (d / "plain.log").string() + " 2>&1 & echo $! > " + (d / "pid").string()),
            0);
  usleep(1500000);
  std::string control;
  sh(kProbe + " --domain 78 --seconds 1 --read-only", &control);
  const std::string pid2 = std::to_string(std::stoi(slurp(d / "pid")));
  for (int i = 0; i < 600 && sh("kill -0 " + pid2 + " 2>/dev/null") == 0; ++i) usleep(100000);
  EXPECT_EQ(control.find("reader: 0 samples"), std::string::npos) << control;
  EXPECT_NE(control.find("samples"), std::string::npos) << control;
  EXPECT_NE(slurp(d / "plain" / "measures.json").find("\"complete\": true"), std::string::npos) << slurp(d / "plain.log");
  const std::string a = slurp(d / "sec" / "commands.csv"), b = slurp(d / "plain" / "commands.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "secured and unsecured commands differ";
  fs::remove_all(d);
}

// The authority's key stays where init ran; the folder a host gets holds its own identities' keys
// and no other private key.
TEST(Security, TheFolderAHostGetsHoldsNoPrivateKeyButItsOwn) {
  const fs::path d = fs::temp_directory_path() / ("foresight_security_hosts_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::string log;
  ASSERT_EQ(sh(kBin + " security init " + (d / "keys").string(), &log), 0) << log;
  EXPECT_TRUE(fs::exists(d / "keys.ca" / "ca_key.pem")) << log;
  EXPECT_NE(log.find("keys.ca"), std::string::npos) << "init does not say where the authority's key is: " << log;
  // A key folder inside the shared folder is refused.
  EXPECT_NE(sh(kBin + " security init " + (d / "k2").string() + " --ca-dir " + (d / "k2" / "ca").string(), &log), 0);
  EXPECT_NE(log.find("inside the folder the hosts get"), std::string::npos) << log;

  // Every private key in a folder, relative to it.
  auto private_keys = [](const fs::path& root) {
    std::vector<std::string> keys;
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file() && slurp(e.path()).find("PRIVATE KEY") != std::string::npos)
        keys.push_back(fs::relative(e.path(), root).string());
    std::sort(keys.begin(), keys.end());
    return keys;
  };
  const auto shared = private_keys(d / "keys");
  EXPECT_EQ(std::find(shared.begin(), shared.end(), "ca_key.pem"), shared.end()) << "the authority's key is in the shared folder";
  for (const auto& k : shared) EXPECT_EQ(k.rfind("identities/", 0), 0u) << k;

  // The two-host example: the robot runs the plant only, the control host everything else.
  const std::string launch = (fs::path(FORESIGHT_SOURCE_DIR) / "launch/two_hosts.textproto").string();
  ASSERT_EQ(sh(kBin + " security export " + (d / "keys").string() + " " + (d / "robot").string() + " --launch " + launch +
                   " --host robot", &log), 0) << log;
  EXPECT_EQ(private_keys(d / "robot"), (std::vector<std::string>{"identities/plant/key.pem"}));
  for (const char* f : {"ca_cert.pem", "governance.p7s", "permissions.p7s", "identities/plant/cert.pem"})
    EXPECT_TRUE(fs::exists(d / "robot" / f)) << f;
  ASSERT_EQ(sh(kBin + " security export " + (d / "keys").string() + " " + (d / "control").string() + " --launch " + launch +
                   " --host control", &log), 0) << log;
  const auto control = private_keys(d / "control");
  EXPECT_EQ(std::find(control.begin(), control.end(), "identities/plant/key.pem"), control.end());
  EXPECT_NE(std::find(control.begin(), control.end(), "identities/controller/key.pem"), control.end());
  // An identity the folder does not have, and a non-empty output, are refused.
  EXPECT_NE(sh(kBin + " security export " + (d / "keys").string() + " " + (d / "x").string() + " --identity nobody", &log), 0);
  EXPECT_NE(log.find("no identity 'nobody'"), std::string::npos) << log;
  EXPECT_NE(sh(kBin + " security export " + (d / "keys").string() + " " + (d / "robot").string() + " --identity plant", &log), 0);
  if (!HasFailure()) fs::remove_all(d);
}

// A document of the folder changed after init (Cyclone says only "dds_create_participant failed:
// Error"): refused before anything starts, naming the file, why and what to do (issue 25, item 8).
TEST(Security, ATamperedPermissionsFileIsRefusedNamingTheFileAndWhatToDo) {
  const fs::path d = fs::temp_directory_path() / ("foresight_security_tamper_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  ASSERT_EQ(sh(kBin + " security init " + (d / "keys").string()), 0);
  const fs::path p7s = d / "keys" / "permissions.p7s";
  std::string text = slurp(p7s);
  const size_t at = text.find("CN=controller,O=Foresight");
  ASSERT_NE(at, std::string::npos) << text.substr(0, 2000);
  text.replace(at, 13, "CN=controllex");  // one grant renamed: the signature no longer holds
  { std::ofstream(p7s) << text; }
  std::string log;
  EXPECT_NE(sh(kBin + " run --quiet --no-record --plant-set 'runtime { duration_s: 1 }' --security " + (d / "keys").string() +
               " --out " + (d / "run").string(), &log), 0);
  EXPECT_NE(log.find(p7s.string() + ": its signature does not verify against"), std::string::npos) << log;
  EXPECT_NE(log.find("foresight security init"), std::string::npos) << log;
  EXPECT_EQ(log.find("dds_create_participant"), std::string::npos) << log;
  EXPECT_EQ(log.find("[plant]"), std::string::npos) << "a component started: " << log;
  EXPECT_NE(slurp(d / "run" / "measures.json").find("its signature does not verify"), std::string::npos);
  // A component started on its own says the same.
  { std::ofstream(d / "c.textproto") << "dds { domain_id: 79 security_dir: \"" << (d / "keys").string() << "\" }\n"; }
  EXPECT_NE(sh(kBin + " controller --config " + (d / "c.textproto").string(), &log), 0);
  EXPECT_NE(log.find(p7s.string() + ": its signature does not verify"), std::string::npos) << log;
  fs::remove_all(d);
}

}  // namespace
