// `foresight sim`: --ideal against an independent rigid-body simulator (Newton-Euler of the two
// links in maximal coordinates with pin-joint constraint forces, classical RK4 at 10 µs; it does
// not use arm.h), CSV errors, --help.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "plant/plant_config.h"

namespace {

// Table 6.1, straight from the configuration (not through arm.h's grouped parameters).
struct Links {
  double l1, l2, r1, r2, m1, m2, i1, i2;
};

Links links() {
  const auto a = foresight::default_arm();
  return {a.l1_m(), a.l2_m(), a.r1_m(), a.r2_m(), a.m1_kg(), a.m2_kg(), a.i1_kgm2(), a.i2_kgm2()};
}

using Vec12 = Eigen::Matrix<double, 12, 1>;  // (x1, y1, φ1, x2, y2, φ2) and their rates

// Body accelerations from Newton-Euler with the four pin constraints (base pin, elbow pin),
// acceleration-level constraints with Baumgarte stabilization; motor torques act on both links.
Vec12 ne_rhs(const Links& L, const Vec12& s, double tau1, double tau2) {
  const double x1 = s[0], y1 = s[1], p1 = s[2], x2 = s[3], y2 = s[4], p2 = s[5];
  const double w1 = s[8], w2 = s[11];
  const double c1 = std::cos(p1), s1 = std::sin(p1), c2 = std::cos(p2), s2 = std::sin(p2);
  Eigen::Matrix<double, 6, 6> mb = Eigen::Matrix<double, 6, 6>::Zero();
  mb.diagonal() << L.m1, L.m1, L.i1, L.m2, L.m2, L.i2;
  Eigen::Matrix<double, 6, 1> force;
  force << 0, 0, tau1 - tau2, 0, 0, tau2;  // joint 2's motor reacts on link 1
  // constraints g = 0: link 1 pinned at the origin, link 2 pinned at link 1's end
  Eigen::Matrix<double, 4, 1> g;
  g << x1 - L.r1 * c1, y1 - L.r1 * s1, x2 - L.r2 * c2 - L.l1 * c1, y2 - L.r2 * s2 - L.l1 * s1;
  Eigen::Matrix<double, 4, 6> G;
  G << 1, 0, L.r1 * s1, 0, 0, 0,  //
      0, 1, -L.r1 * c1, 0, 0, 0,  //
      0, 0, L.l1 * s1, 1, 0, L.r2 * s2,  //
      0, 0, -L.l1 * c1, 0, 1, -L.r2 * c2;
  const Eigen::Matrix<double, 6, 1> v = s.tail<6>();
  Eigen::Matrix<double, 4, 1> gdot_v;  // Ġ v
  gdot_v << L.r1 * c1 * w1 * w1, L.r1 * s1 * w1 * w1, L.l1 * c1 * w1 * w1 + L.r2 * c2 * w2 * w2,
      L.l1 * s1 * w1 * w1 + L.r2 * s2 * w2 * w2;
  const double alpha = 20.0;
  const Eigen::Matrix<double, 4, 1> rhs_c = -gdot_v - 2 * alpha * (G * v) - alpha * alpha * g;
  Eigen::Matrix<double, 10, 10> kkt = Eigen::Matrix<double, 10, 10>::Zero();
  kkt.topLeftCorner<6, 6>() = mb;
  kkt.topRightCorner<6, 4>() = G.transpose();
  kkt.bottomLeftCorner<4, 6>() = G;
  Eigen::Matrix<double, 10, 1> b;
  b << force, rhs_c;
  const Eigen::Matrix<double, 10, 1> sol = kkt.partialPivLu().solve(b);
  Vec12 ds;
  ds << v, sol.head<6>();
  return ds;
}

std::string tmp(const std::string& name) { return std::string(PLANT_TEST_TMP) + "/" + name; }

int run_sim(std::vector<std::string> args) {
  args.insert(args.begin(), "sim");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return foresight::cmd::sim(static_cast<int>(argv.size()), argv.data());
}

std::vector<std::vector<double>> read_csv(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, *header);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) r.push_back(std::stod(f));
    rows.push_back(r);
  }
  return rows;
}

double tau1_at(double t) { return 3.0 * std::sin(2 * M_PI * 0.7 * t) + 1.0; }
double tau2_at(double t) { return 0.4 * std::cos(2 * M_PI * 1.1 * t); }

TEST(SimCli, IdealAgreesWithIndependentNewtonEulerSimulator) {
  const double duration = 3.0;
  {
    std::ofstream f(tmp("ideal_in.csv"));
    f.precision(17);
    f << "t,tau1,tau2\n";
    for (int k = 0; k < 3000; ++k) f << k * 1e-3 << "," << tau1_at(k * 1e-3) << "," << tau2_at(k * 1e-3) << "\n";
    f << duration << ",0,0\n";
  }
  const double q0[2] = {-0.4, 1.3};
  ASSERT_EQ(run_sim({"--torques", tmp("ideal_in.csv"), "--out", tmp("ideal_out.csv"), "--q0", "-0.4,1.3", "--ideal"}), 0);
  std::string header;
  const auto rows = read_csv(tmp("ideal_out.csv"), &header);
  EXPECT_EQ(header, "t,q1,q2,qd1,qd2,x,y,fx,fy");
  ASSERT_EQ(rows.size(), 3001u);

  const Links L = links();
  Vec12 s = Vec12::Zero();
  const double p1 = q0[0], p2 = q0[0] + q0[1];
  s.head<6>() << L.r1 * std::cos(p1), L.r1 * std::sin(p1), p1, L.l1 * std::cos(p1) + L.r2 * std::cos(p2),
      L.l1 * std::sin(p1) + L.r2 * std::sin(p2), p2;
  const int sub = 100;  // RK4 at 10 µs
  const double h = 1e-3 / sub;
  double worst = 0, travelled = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    const double q1 = s[2], q2 = s[5] - s[2];
    worst = std::max({worst, std::abs(rows[k][1] - q1), std::abs(rows[k][2] - q2)});
    travelled = std::max(travelled, std::abs(q1 - q0[0]) + std::abs(q2 - q0[1]));
    // tip from the bodies: link 2's end
    EXPECT_NEAR(rows[k][5], s[3] + (L.l2 - L.r2) * std::cos(s[5]), 1e-6);
    EXPECT_NEAR(rows[k][6], s[4] + (L.l2 - L.r2) * std::sin(s[5]), 1e-6);
    EXPECT_EQ(rows[k][7], 0.0) << "no wall in --ideal";
    if (k + 1 == rows.size()) break;
    const double t1 = tau1_at(static_cast<double>(k) * 1e-3), t2 = tau2_at(static_cast<double>(k) * 1e-3);
    for (int i = 0; i < sub; ++i) {
      const Vec12 k1 = ne_rhs(L, s, t1, t2), k2 = ne_rhs(L, s + 0.5 * h * k1, t1, t2),
                  k3 = ne_rhs(L, s + 0.5 * h * k2, t1, t2), k4 = ne_rhs(L, s + h * k3, t1, t2);
      s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  EXPECT_LT(worst, 1e-6) << "rad";
  EXPECT_GT(travelled, 1.0) << "the test must exercise the dynamics";
  std::printf("largest joint-angle difference to the Newton-Euler simulator over 3 s: %.3g rad\n", worst);
}

TEST(SimCli, RefusesBadLinesWithFileAndLine) {
  struct Bad {
    std::string text, expect;
  };
  for (const Bad& b : {Bad{"t,tau1,tau2\n0,1,2\n0.001,1\n", ":3: expected 3 fields"},
                       Bad{"0,1,2\n0.001,abc,2\n", ":2: field 'tau1' is not a number"},
                       Bad{"0,1,2\n0.002,1,2\n0.001,1,2\n", ":3: time 0.001 s does not increase"},
                       Bad{"0,1,2\n0.001,nan,2\n", ":2: field 'tau1' is not finite"}}) {
    {
      std::ofstream f(tmp("bad.csv"));
      f << b.text;
    }
    ::testing::internal::CaptureStderr();
    const int rc = run_sim({"--torques", tmp("bad.csv"), "--out", tmp("bad_out.csv")});
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(rc, 0);
    EXPECT_NE(err.find(tmp("bad.csv") + b.expect), std::string::npos) << err;
  }
  ::testing::internal::CaptureStderr();
  EXPECT_NE(run_sim({"--torques", tmp("missing.csv"), "--out", tmp("x.csv")}), 0);
  ::testing::internal::GetCapturedStderr();
}

TEST(SimCli, HelpAndMissingOptions) {
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(run_sim({"--help"}), 0);
  const std::string help = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(help.find("--torques"), std::string::npos);
  EXPECT_NE(help.find("--ideal"), std::string::npos);
  ::testing::internal::CaptureStderr();
  EXPECT_NE(run_sim({"--out", tmp("x.csv")}), 0);
  ::testing::internal::GetCapturedStderr();
}

// The full plant (default config) in open loop: pushing the tip into the wall gives a positive
// normal force on the wall.
TEST(SimCli, DefaultPlantReportsWallForce) {
  {
    std::ofstream f(tmp("push_in.csv"));
    f << "0,-20,5\n1.0,-20,5\n";
  }
  ASSERT_EQ(run_sim({"--torques", tmp("push_in.csv"), "--out", tmp("push_out.csv"), "--q0", "-0.5,1.4"}), 0);
  std::string header;
  const auto rows = read_csv(tmp("push_out.csv"), &header);
  ASSERT_EQ(rows.size(), 1001u);
  double fmax = 0;
  for (const auto& r : rows) fmax = std::max(fmax, r[7]);
  EXPECT_GT(fmax, 1.0);
}

}  // namespace
