// trajopt: the two-mass backflip model and its NLP. Analytic Jacobians against central
// finite differences, the flight's conservation laws, a solve that meets every constraint,
// infeasible and invalid settings ending with a status or a clear error, and
// `umv guideline trajopt` writing a point list the stunt format accepts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <unistd.h>

#include "trajopt/backflip.h"
#include "umv_cli.h"

namespace trajopt {
namespace {

namespace fs = std::filesystem;

State RandomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s << u(rng), 0.6 + 0.2 * u(rng), 1.5 + u(rng), u(rng), 3.0 * u(rng), 5.0 * u(rng), 0.45 + 0.2 * u(rng), u(rng);
  return s;
}

TEST(TrajoptTest, DynamicsJacobiansMatchFiniteDifferences) {
  const TwoMassModel m;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const State s = RandomState(rng);
    Control c;
    c << 30 * u(rng), 40 * u(rng), 50 * u(rng), 250 + 50 * u(rng);
    Eigen::Matrix<double, 8, 8> A;
    Eigen::Matrix<double, 8, 4> B;
    Dynamics(m, s, c, &A, &B);
    const double e = 1e-6;
    for (int j = 0; j < 8; ++j) {
      State p = s, q = s;
      p[j] += e, q[j] -= e;
      const State fd = (Dynamics(m, p, c) - Dynamics(m, q, c)) / (2 * e);
      for (int i = 0; i < 8; ++i) EXPECT_NEAR(A(i, j), fd[i], 1e-6 * (1 + std::abs(fd[i]))) << i << "," << j;
    }
    for (int j = 0; j < 4; ++j) {
      Control p = c, q = c;
      p[j] += e, q[j] -= e;
      const State fd = (Dynamics(m, s, p) - Dynamics(m, s, q)) / (2 * e);
      for (int i = 0; i < 8; ++i) EXPECT_NEAR(B(i, j), fd[i], 1e-6 * (1 + std::abs(fd[i]))) << i << "," << j;
    }
  }
}

// RK4 in flight (no contact force) while the joint moves: angular momentum about the centre
// of mass is conserved, the centre of mass flies a parabola
TEST(TrajoptTest, FlightConservesAngularMomentumAndIsBallistic) {
  const TwoMassModel m;
  State s;
  s << 0.0, 1.0, 1.2, 2.5, 0.3, 6.0, 0.6, 0.0;
  const State s0 = s;
  const double L0 = AngularMomentum(m, s);
  const double dt = 1e-4;
  double t = 0.0;
  for (int k = 0; k < 5000; ++k, t += dt) {
    Control c = Control::Zero();
    c[kHdd] = -8.0 * std::cos(10.0 * t);  // the boing folds and unfolds
    const State k1 = Dynamics(m, s, c), k2 = Dynamics(m, s + 0.5 * dt * k1, c),
                k3 = Dynamics(m, s + 0.5 * dt * k2, c), k4 = Dynamics(m, s + dt * k3, c);
    s += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_GT(std::abs(s[kH] - s0[kH]), 0.05);  // the inertia did change
  EXPECT_NEAR(AngularMomentum(m, s), L0, 1e-8 * std::abs(L0));
  EXPECT_NEAR(s[kX], s0[kX] + s0[kXd] * t, 1e-9);
  EXPECT_NEAR(s[kZ], s0[kZ] + s0[kZd] * t - 0.5 * m.gravity * t * t, 1e-9);
}

BackflipProblem SmallProblem() {
  BackflipProblem p;
  p.contact_intervals = 6;
  p.flight_intervals = 8;
  p.t_contact_max = 0.8;
  return p;
}

TEST(TrajoptTest, NlpGradientAndJacobianMatchFiniteDifferences) {
  const BackflipNlp nlp(SmallProblem());
  std::vector<double> x;
  nlp.InitialGuess(x);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (double& v : x) v += u(rng) * (1.0 + std::abs(v));  // off the guess: every term counts
  const int n = nlp.num_vars(), m = nlp.num_constraints();
  std::vector<double> grad(static_cast<std::size_t>(n)), values(nlp.JacobianStructure().size());
  nlp.Gradient(x.data(), grad.data());
  nlp.JacobianValues(x.data(), values.data());
  // the sparse Jacobian as a dense one (entries may repeat: they add)
  std::vector<double> J(static_cast<std::size_t>(n * m), 0.0);
  for (std::size_t k = 0; k < values.size(); ++k) {
    const auto [r, c] = nlp.JacobianStructure()[k];
    J[static_cast<std::size_t>(r * n + c)] += values[k];
  }
  std::vector<double> gp(static_cast<std::size_t>(m)), gm(static_cast<std::size_t>(m));
  for (int j = 0; j < n; ++j) {
    const double e = 1e-6 * (1.0 + std::abs(x[static_cast<std::size_t>(j)]));
    std::vector<double> xp = x, xm = x;
    xp[static_cast<std::size_t>(j)] += e, xm[static_cast<std::size_t>(j)] -= e;
    const double fd = (nlp.Objective(xp.data()) - nlp.Objective(xm.data())) / (2 * e);
    EXPECT_NEAR(grad[static_cast<std::size_t>(j)], fd, 1e-6 * (1 + std::abs(fd))) << "gradient " << j;
    nlp.Constraints(xp.data(), gp.data());
    nlp.Constraints(xm.data(), gm.data());
    for (int i = 0; i < m; ++i) {
      const double d = (gp[static_cast<std::size_t>(i)] - gm[static_cast<std::size_t>(i)]) / (2 * e);
      ASSERT_NEAR(J[static_cast<std::size_t>(i * n + j)], d, 1e-5 * (1 + std::abs(d))) << "row " << i << " col " << j;
    }
  }
}

TEST(TrajoptTest, SolvedBackflipMeetsEveryConstraint) {
  BackflipProblem p;
  p.t_contact_max = 0.8;
  const BackflipSolution s = SolveBackflip(p);
  ASSERT_TRUE(s.success) << s.status;
  EXPECT_LT(s.max_violation, 1e-6);
  const TwoMassModel& m = p.model;
  const int N = p.contact_intervals + p.flight_intervals;
  ASSERT_EQ(static_cast<int>(s.states.size()), N + 1);
  EXPECT_NEAR(s.states.back()[kPhi], 2 * std::numbers::pi, 1e-9);     // a full backward turn
  EXPECT_NEAR(LowerHeight(m, s.states.back()), m.lower_height, 1e-6);  // back on the wheels
  EXPECT_GE(LowerPosition(m, s.states.back()).x(), p.min_advance - 1e-9);
  EXPECT_LE(s.t_contact, p.t_contact_max + 1e-9);
  for (int k = 0; k <= N; ++k) {
    const State& st = s.states[static_cast<std::size_t>(k)];
    EXPECT_GE(st[kH], m.h_min - 1e-9);
    EXPECT_LE(st[kH], m.h_max + 1e-9);
    if (k <= p.contact_intervals) EXPECT_NEAR(LowerHeight(m, st), m.lower_height, 1e-6) << k;
    else EXPECT_GE(LowerHeight(m, st), m.lower_height - 1e-6) << k;
  }
  double tau_peak = 0.0, rw_peak = 0.0;
  for (int k = 0; k < p.contact_intervals; ++k) {
    const Control& u = s.controls[static_cast<std::size_t>(k)];
    EXPECT_GE(u[kFz], -1e-9);
    EXPECT_LE(std::abs(u[kRw]), m.friction * u[kFz] + 1e-6);
    EXPECT_LE(std::abs(u[kTau]), 0.5 * m.wheelbase * u[kFz] + 1e-6);
    tau_peak = std::max(tau_peak, std::abs(u[kTau]));
    rw_peak = std::max(rw_peak, std::abs(u[kRw]));
  }
  // the boing joint's torque and the rear motor's traction limit the push-off; the torque binds
  EXPECT_LE(tau_peak, m.tau_max + 1e-6);
  EXPECT_LE(rw_peak, m.rw_max + 1e-6);
  EXPECT_GT(tau_peak, 0.99 * m.tau_max);
  // angular momentum is constant over the flight (trapezoidal, so to the grid's accuracy)
  const double L_lift = AngularMomentum(m, s.states[static_cast<std::size_t>(p.contact_intervals)]);
  EXPECT_GT(L_lift, 1.0);
  EXPECT_NEAR(AngularMomentum(m, s.states.back()), L_lift, 0.05 * L_lift);
  // the same problem gives the same answer
  const BackflipSolution again = SolveBackflip(p);
  EXPECT_EQ(again.iterations, s.iterations);
  EXPECT_EQ(again.states.back(), s.states.back());
}

TEST(TrajoptTest, InfeasibleAndInvalidSettingsEndWithAStatusOrAClearError) {
  BackflipProblem p = SmallProblem();
  // 50 m in 0.6 s: the push the joint limits allow cannot get there
  p.min_advance = 50.0;
  p.t_contact_max = 0.3;
  p.t_flight_max = 0.3;
  p.max_iterations = 200;
  const BackflipSolution s = SolveBackflip(p);
  EXPECT_FALSE(s.success);
  EXPECT_FALSE(s.status.empty());
  EXPECT_NE(s.status, "Solve_Succeeded");
  auto error = [](BackflipProblem q) {
    try {
      ValidateBackflipProblem(q, "test.yaml");
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BackflipProblem zero = SmallProblem();
  zero.model.m_upper = 0.0;
  EXPECT_NE(error(zero).find("model.m_upper"), std::string::npos) << error(zero);
  BackflipProblem range = SmallProblem();
  range.model.h_min = 0.8;
  EXPECT_NE(error(range).find("model.h_min must be below model.h_max"), std::string::npos) << error(range);
}

TEST(TrajoptTest, CommandWritesAGuidelineTheStuntFormatAccepts) {
  const fs::path dir = fs::temp_directory_path() / ("umv_trajopt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string csv = (dir / "flip.csv").string(), svg = (dir / "flip.svg").string();
  auto r = umv_test::RunUmv("guideline trajopt --config configs/backflip_trajopt.yaml --out " + csv +
                            " --plot " + svg);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("Solve_Succeeded"), std::string::npos) << r.out;
  // the limits come from the UMV's parameters: lower-body joint 200 N m, rear wheel 20 N m / 0.2 m
  EXPECT_NE(r.out.find("couple up to 200 N m, traction up to 100 N"), std::string::npos) << r.out;
  std::ofstream(dir / "flip.yaml") << "name: Flip\nguideline:\n  type: points\n  file: flip.csv\n"
                                      "waypoints: 16\nmargin: 0.3\n";
  r = umv_test::RunUmv("guideline check " + (dir / "flip.yaml").string());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(std::ifstream(svg).peek(), EOF);
  // an infeasible problem: exit 1 with IPOPT's status, the guideline already there untouched
  std::ofstream(dir / "short.yaml") << "min_advance: 50\nt_contact_max: 0.3\nt_flight_max: 0.3\n"
                                       "max_iterations: 200\ncontact_intervals: 6\nflight_intervals: 8\n";
  std::ofstream(csv) << "keep";
  r = umv_test::RunUmv("guideline trajopt --config " + (dir / "short.yaml").string() + " --out " + csv);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("IPOPT ended with"), std::string::npos) << r.err;
  std::string kept;
  std::ifstream(csv) >> kept;
  EXPECT_EQ(kept, "keep");
  // bad settings: exit 2 naming the file and the key
  std::ofstream(dir / "bad.yaml") << "model:\n  m_lower: 0\n";
  r = umv_test::RunUmv("guideline trajopt --config " + (dir / "bad.yaml").string() + " --out " + csv);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("model.m_lower"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace trajopt
