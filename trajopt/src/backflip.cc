#include "trajopt/backflip.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace trajopt {
namespace {

constexpr double kInf = 1e19;  // IPOPT's "no bound"
constexpr double kPi = std::numbers::pi;

const char* StatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

// IPOPT's view of a BackflipNlp; keeps the last iterate IPOPT reports
class Adapter : public Ipopt::TNLP {
 public:
  explicit Adapter(const BackflipNlp& nlp) : nlp_(nlp) {}
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nlp_.num_vars();
    m = nlp_.num_constraints();
    nnz_jac = static_cast<Ipopt::Index>(nlp_.JacobianStructure().size());
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    std::vector<double> lo, hi, glo, ghi;
    nlp_.Bounds(lo, hi, glo, ghi);
    std::copy_n(lo.begin(), n, x_l);
    std::copy_n(hi.begin(), n, x_u);
    std::copy_n(glo.begin(), m, g_l);
    std::copy_n(ghi.begin(), m, g_u);
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (!init_x) return false;
    std::vector<double> x0;
    nlp_.InitialGuess(x0);
    std::copy_n(x0.begin(), n, x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = nlp_.Objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    nlp_.Gradient(x, g);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    nlp_.Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      const auto& s = nlp_.JacobianStructure();
      for (std::size_t k = 0; k < s.size(); ++k) {
        rows[k] = s[k].first;
        cols[k] = s[k].second;
      }
    } else {
      nlp_.JacobianValues(x, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number*, Ipopt::Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
    g_.assign(g, g + m);
    objective_ = obj;
  }
  std::vector<double> x_, g_;
  double objective_ = 0.0;

 private:
  const BackflipNlp& nlp_;
};

}  // namespace

// ---- the model -----------------------------------------------------------------------------

State Dynamics(const TwoMassModel& m, const State& s, const Control& u, Eigen::Matrix<double, 8, 8>* a,
               Eigen::Matrix<double, 8, 4>* b) {
  const double M = m.total(), c2 = m.m_upper / M, mu = m.m_lower * m.m_upper / M;
  const double phi = s[kPhi], phid = s[kPhid], h = s[kH], hd = s[kHd];
  const double sn = std::sin(phi), cs = std::cos(phi);
  const double tau = u[kTau], rw = u[kRw], fz = u[kFz];
  const double I = m.inertia + mu * h * h;
  // pitch torque about the centre of mass: the motor's tau, the ground force at the bike's
  // mass (r_w, f_z), and d/dt(I) phid from the joint moving
  const double N = tau + c2 * h * (sn * fz + cs * rw) - 2.0 * mu * h * hd * phid;
  State f;
  f << s[kXd], s[kZd], rw / M, fz / M - m.gravity, phid, N / I, hd, u[kHdd];
  if (a) {
    a->setZero();
    (*a)(kX, kXd) = 1.0;
    (*a)(kZ, kZd) = 1.0;
    (*a)(kPhi, kPhid) = 1.0;
    (*a)(kH, kHd) = 1.0;
    (*a)(kPhid, kPhi) = c2 * h * (cs * fz - sn * rw) / I;
    (*a)(kPhid, kPhid) = -2.0 * mu * h * hd / I;
    const double dN_dh = c2 * (sn * fz + cs * rw) - 2.0 * mu * hd * phid;
    (*a)(kPhid, kH) = (dN_dh * I - N * 2.0 * mu * h) / (I * I);
    (*a)(kPhid, kHd) = -2.0 * mu * h * phid / I;
  }
  if (b) {
    b->setZero();
    (*b)(kXd, kRw) = 1.0 / M;
    (*b)(kZd, kFz) = 1.0 / M;
    (*b)(kPhid, kTau) = 1.0 / I;
    (*b)(kPhid, kRw) = c2 * h * cs / I;
    (*b)(kPhid, kFz) = c2 * h * sn / I;
    (*b)(kHd, kHdd) = 1.0;
  }
  return f;
}

// the bike's mass sits at c - (m_upper / M) h e, e = (-sin phi, cos phi) pointing to the boing
Eigen::Vector2d LowerPosition(const TwoMassModel& m, const State& s) {
  const double c2 = m.m_upper / m.total();
  return {s[kX] + c2 * s[kH] * std::sin(s[kPhi]), s[kZ] - c2 * s[kH] * std::cos(s[kPhi])};
}
double LowerHeight(const TwoMassModel& m, const State& s) { return LowerPosition(m, s).y(); }
Eigen::Vector2d UpperPosition(const TwoMassModel& m, const State& s) {
  const double c1 = m.m_lower / m.total();
  return {s[kX] - c1 * s[kH] * std::sin(s[kPhi]), s[kZ] + c1 * s[kH] * std::cos(s[kPhi])};
}
double AngularMomentum(const TwoMassModel& m, const State& s) {
  const double mu = m.m_lower * m.m_upper / m.total();
  return (m.inertia + mu * s[kH] * s[kH]) * s[kPhid];
}

// ---- settings ------------------------------------------------------------------------------

common::Fields BackflipFields(BackflipProblem& p) {
  common::Fields f;
  TwoMassModel& m = p.model;
  f.push_back({"model.m_lower", &m.m_lower, 1e-3, 1e4, "kg", "bike mass: frame, fork, wheels"});
  f.push_back({"model.m_upper", &m.m_upper, 1e-3, 1e4, "kg", "boing mass: links and batteries"});
  f.push_back({"model.inertia", &m.inertia, 0.0, 1e4, "kg m^2", "the bodies' own pitch inertia"});
  f.push_back({"model.gravity", &m.gravity, 0.0, 100.0, "m/s^2", "gravity"});
  f.push_back({"model.wheelbase", &m.wheelbase, 0.0, 10.0, "m", "pitch torque up to f_z wheelbase / 2"});
  f.push_back({"model.friction", &m.friction, 0.0, 10.0, "-", "|r_w| <= friction f_z"});
  f.push_back({"model.lower_height", &m.lower_height, 0.0, 10.0, "m", "bike mass height on the ground"});
  f.push_back({"model.h_min", &m.h_min, 1e-3, 10.0, "m", "shortest joint length"});
  f.push_back({"model.h_max", &m.h_max, 1e-3, 10.0, "m", "longest joint length"});
  f.push_back({"model.hd_max", &m.hd_max, 1e-3, 100.0, "m/s", "joint speed limit"});
  f.push_back({"model.hdd_max", &m.hdd_max, 1e-3, 1e4, "m/s^2", "joint acceleration limit"});
  f.push_back({"model.tau_max", &m.tau_max, 0.0, 1e5, "N m", "pitch torque limit on the ground"});
  f.push_back({"model.rw_max", &m.rw_max, 0.0, 1e5, "N", "traction limit (the rear wheel's motor)"});
  f.push_back({"contact_intervals", &p.contact_intervals, 2, 1000, "-", "collocation intervals on the ground"});
  f.push_back({"flight_intervals", &p.flight_intervals, 2, 1000, "-", "collocation intervals in the air"});
  f.push_back({"speed", &p.speed, 0.0, 20.0, "m/s", "forward speed at the start"});
  f.push_back({"h_start", &p.h_start, 1e-3, 10.0, "m", "joint length at the start"});
  f.push_back({"rotation_deg", &p.rotation_deg, 1.0, 1080.0, "deg", "backward rotation at landing"});
  f.push_back({"min_advance", &p.min_advance, -100.0, 100.0, "m", "the bike lands at least this far ahead"});
  f.push_back({"t_contact_min", &p.t_contact_min, 1e-3, 100.0, "s", "shortest ground phase"});
  f.push_back({"t_contact_max", &p.t_contact_max, 1e-3, 100.0, "s", "longest ground phase"});
  f.push_back({"t_flight_min", &p.t_flight_min, 1e-3, 100.0, "s", "shortest flight"});
  f.push_back({"t_flight_max", &p.t_flight_max, 1e-3, 100.0, "s", "longest flight"});
  f.push_back({"w_hdd", &p.w_hdd, 0.0, 1e6, "-", "objective weight of hdd^2"});
  f.push_back({"w_tau", &p.w_tau, 0.0, 1e6, "-", "objective weight of tau^2"});
  f.push_back({"w_rw", &p.w_rw, 0.0, 1e6, "-", "objective weight of r_w^2"});
  f.push_back({"run_out", &p.run_out, 0.0, 100.0, "m", "guideline: straight on after landing"});
  f.push_back({"max_iterations", &p.max_iterations, 1, 1000000, "-", "IPOPT iteration limit"});
  f.push_back({"tolerance", &p.tolerance, 1e-12, 1.0, "-", "IPOPT convergence tolerance"});
  f.push_back({"check_derivatives", &p.check_derivatives, 0, 0, "-", "run IPOPT's derivative test"});
  f.push_back({"print_level", &p.print_level, 0, 12, "-", "IPOPT output level"});
  return f;
}

void ValidateBackflipProblem(const BackflipProblem& p, const std::string& origin) {
  BackflipProblem copy = p;
  common::CheckFieldRanges(BackflipFields(copy), origin);
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw common::ConfigError(origin + ": " + what);
  };
  const TwoMassModel& m = p.model;
  need(m.h_min < m.h_max, "model.h_min must be below model.h_max");
  need(p.h_start >= m.h_min && p.h_start <= m.h_max, "h_start must lie in [model.h_min, model.h_max]");
  need(p.t_contact_min <= p.t_contact_max, "t_contact_min must not exceed t_contact_max");
  need(p.t_flight_min <= p.t_flight_max, "t_flight_min must not exceed t_flight_max");
}

void LoadBackflipProblem(const std::string& path, BackflipProblem& p) {
  const std::string text = common::ReadFile(path, "the trajectory optimization settings",
                                            "configs/backflip_trajopt.yaml is an example", common::kTextFileLimit);
  common::ParseFields(text, BackflipFields(p), path, "configs/backflip_trajopt.yaml");
  ValidateBackflipProblem(p, path);
}

// ---- the NLP -------------------------------------------------------------------------------

BackflipNlp::BackflipNlp(const BackflipProblem& p)
    : p_(p), nc_(p.contact_intervals), nf_(p.flight_intervals) {
  const int N = nc_ + nf_;
  n_ = 2 + 8 * (N + 1) + 4 * N;
  // rows: defects 8N, contact height at nodes 1..nc, cones 4 per contact interval,
  // clearance at flight nodes nc+1..N-1, landing height at node N
  m_ = 8 * N + nc_ + 4 * nc_ + (N - 1 - nc_) + 1;
  int row = 0;
  for (int k = 0; k < N; ++k, row += 8)
    for (int i = 0; i < 8; ++i) {
      structure_.emplace_back(row + i, k < nc_ ? 0 : 1);
      for (int j = 0; j < 8; ++j) structure_.emplace_back(row + i, StateVar(k) + j);
      for (int j = 0; j < 8; ++j) structure_.emplace_back(row + i, StateVar(k + 1) + j);
      for (int j = 0; j < 4; ++j) structure_.emplace_back(row + i, ControlVar(k) + j);
    }
  auto height_row = [&](int node) {
    for (int j : {kZ, kPhi, kH}) structure_.emplace_back(row, StateVar(node) + j);
    ++row;
  };
  for (int k = 1; k <= nc_; ++k) height_row(k);
  for (int k = 0; k < nc_; ++k)
    for (int c = 0; c < 4; ++c, ++row) {
      structure_.emplace_back(row, ControlVar(k) + (c < 2 ? kRw : kTau));
      structure_.emplace_back(row, ControlVar(k) + kFz);
    }
  for (int k = nc_ + 1; k < N; ++k) height_row(k);
  height_row(N);
}

void BackflipNlp::Bounds(std::vector<double>& lo, std::vector<double>& hi, std::vector<double>& glo,
                         std::vector<double>& ghi) const {
  const TwoMassModel& m = p_.model;
  const int N = nc_ + nf_;
  lo.assign(static_cast<std::size_t>(n_), -kInf);
  hi.assign(static_cast<std::size_t>(n_), kInf);
  lo[0] = p_.t_contact_min, hi[0] = p_.t_contact_max;
  lo[1] = p_.t_flight_min, hi[1] = p_.t_flight_max;
  const double rotation = p_.rotation_deg * kPi / 180.0;
  for (int k = 0; k <= N; ++k) {
    const auto v = static_cast<std::size_t>(StateVar(k));
    lo[v + kH] = m.h_min, hi[v + kH] = m.h_max;
    lo[v + kHd] = -m.hd_max, hi[v + kHd] = m.hd_max;
    lo[v + kXd] = 0.0;  // always moving forward
    lo[v + kPhi] = -0.5, hi[v + kPhi] = rotation + 0.5;
  }
  // the start: upright, standing on both wheels at the forward speed
  const auto s0 = static_cast<std::size_t>(StateVar(0));
  const double start[8] = {0.0, m.lower_height + (m.m_upper / m.total()) * p_.h_start, p_.speed, 0.0, 0.0, 0.0,
                           p_.h_start, 0.0};
  for (int i = 0; i < 8; ++i) lo[s0 + static_cast<std::size_t>(i)] = hi[s0 + static_cast<std::size_t>(i)] = start[i];
  // the landing: the full rotation, far enough ahead (phi = rotation, so sin phi = 0 when
  // it is a multiple of 360 and x is the bike's x)
  const auto sN = static_cast<std::size_t>(StateVar(N));
  lo[sN + kPhi] = hi[sN + kPhi] = rotation;
  lo[sN + kX] = p_.min_advance;
  for (int k = 0; k < N; ++k) {
    const auto u = static_cast<std::size_t>(ControlVar(k));
    lo[u + kHdd] = -m.hdd_max, hi[u + kHdd] = m.hdd_max;
    if (k < nc_) {
      lo[u + kFz] = 0.0;
      lo[u + kTau] = -m.tau_max, hi[u + kTau] = m.tau_max;
      lo[u + kRw] = -m.rw_max, hi[u + kRw] = m.rw_max;
    } else {  // flight: no contact force or torque
      for (int j : {kTau, kRw, kFz}) lo[u + static_cast<std::size_t>(j)] = hi[u + static_cast<std::size_t>(j)] = 0.0;
    }
  }
  glo.assign(static_cast<std::size_t>(m_), 0.0);
  ghi.assign(static_cast<std::size_t>(m_), 0.0);
  std::size_t row = 8 * static_cast<std::size_t>(N) + static_cast<std::size_t>(nc_);  // defects, heights: = 0
  for (int k = 0; k < 4 * nc_; ++k, ++row) glo[row] = -kInf;                       // cones: <= 0
  for (int k = nc_ + 1; k < N; ++k, ++row) ghi[row] = kInf;                        // clearance: >= 0
}

void BackflipNlp::InitialGuess(std::vector<double>& x) const {
  const TwoMassModel& m = p_.model;
  const int N = nc_ + nf_;
  x.assign(static_cast<std::size_t>(n_), 0.0);
  const double tc = std::clamp(0.4, p_.t_contact_min, p_.t_contact_max);
  const double tf = std::clamp(0.7, p_.t_flight_min, p_.t_flight_max);
  x[0] = tc, x[1] = tf;
  const double rotation = p_.rotation_deg * kPi / 180.0;
  const double z0 = m.lower_height + (m.m_upper / m.total()) * p_.h_start;
  const double vz = 0.5 * m.gravity * tf;  // a ballistic flight of tf
  for (int k = 0; k <= N; ++k) {
    State s;
    if (k <= nc_) {
      const double t = tc * k / nc_;
      s << p_.speed * t, z0, p_.speed, 0.0, 0.0, 0.0, p_.h_start, 0.0;
    } else {
      const double t = tf * (k - nc_) / nf_;
      s << p_.speed * (tc + t), z0 + vz * t - 0.5 * m.gravity * t * t, p_.speed, vz - m.gravity * t,
          rotation * t / tf, rotation / tf, p_.h_start, 0.0;
    }
    std::copy_n(s.data(), 8, x.begin() + StateVar(k));
  }
  for (int k = 0; k < nc_; ++k) x[static_cast<std::size_t>(ControlVar(k) + kFz)] = m.total() * m.gravity;
}

State BackflipNlp::StateAt(const double* x, int node) const { return Eigen::Map<const State>(x + StateVar(node)); }
Control BackflipNlp::ControlAt(const double* x, int k) const { return Eigen::Map<const Control>(x + ControlVar(k)); }

double BackflipNlp::Effort(const Control& u) const {
  return p_.w_hdd * u[kHdd] * u[kHdd] + p_.w_tau * u[kTau] * u[kTau] + p_.w_rw * u[kRw] * u[kRw];
}

double BackflipNlp::Objective(const double* x) const {
  double J = 0.0;
  for (int k = 0; k < nc_ + nf_; ++k) J += Dt(x, k) * Effort(ControlAt(x, k));
  return J;
}

void BackflipNlp::Gradient(const double* x, double* grad) const {
  std::fill(grad, grad + n_, 0.0);
  for (int k = 0; k < nc_ + nf_; ++k) {
    const Control u = ControlAt(x, k);
    const double dt = Dt(x, k);
    grad[k < nc_ ? 0 : 1] += Effort(u) / (k < nc_ ? nc_ : nf_);
    double* g = grad + ControlVar(k);
    g[kHdd] += dt * 2.0 * p_.w_hdd * u[kHdd];
    g[kTau] += dt * 2.0 * p_.w_tau * u[kTau];
    g[kRw] += dt * 2.0 * p_.w_rw * u[kRw];
  }
}

void BackflipNlp::Constraints(const double* x, double* g) const {
  const TwoMassModel& m = p_.model;
  const int N = nc_ + nf_;
  int row = 0;
  for (int k = 0; k < N; ++k, row += 8) {
    const State a = StateAt(x, k), b = StateAt(x, k + 1);
    const Control u = ControlAt(x, k);
    const State d = b - a - 0.5 * Dt(x, k) * (Dynamics(m, a, u) + Dynamics(m, b, u));
    std::copy_n(d.data(), 8, g + row);
  }
  for (int k = 1; k <= nc_; ++k) g[row++] = LowerHeight(m, StateAt(x, k)) - m.lower_height;
  for (int k = 0; k < nc_; ++k) {
    const Control u = ControlAt(x, k);
    g[row++] = u[kRw] - m.friction * u[kFz];
    g[row++] = -u[kRw] - m.friction * u[kFz];
    g[row++] = u[kTau] - 0.5 * m.wheelbase * u[kFz];
    g[row++] = -u[kTau] - 0.5 * m.wheelbase * u[kFz];
  }
  for (int k = nc_ + 1; k <= N; ++k) g[row++] = LowerHeight(m, StateAt(x, k)) - m.lower_height;
}

void BackflipNlp::JacobianValues(const double* x, double* values) const {
  const TwoMassModel& m = p_.model;
  const int N = nc_ + nf_;
  const double c2 = m.m_upper / m.total();
  std::size_t v = 0;
  for (int k = 0; k < N; ++k) {
    const State a = StateAt(x, k), b = StateAt(x, k + 1);
    const Control u = ControlAt(x, k);
    Eigen::Matrix<double, 8, 8> Aa, Ab;
    Eigen::Matrix<double, 8, 4> Ba, Bb;
    const State fa = Dynamics(m, a, u, &Aa, &Ba), fb = Dynamics(m, b, u, &Ab, &Bb);
    const double dt = Dt(x, k);
    const double ddt = 1.0 / (k < nc_ ? nc_ : nf_);  // d dt / d T_phase
    for (int i = 0; i < 8; ++i) {
      values[v++] = -0.5 * ddt * (fa[i] + fb[i]);
      for (int j = 0; j < 8; ++j) values[v++] = (i == j ? -1.0 : 0.0) - 0.5 * dt * Aa(i, j);
      for (int j = 0; j < 8; ++j) values[v++] = (i == j ? 1.0 : 0.0) - 0.5 * dt * Ab(i, j);
      for (int j = 0; j < 4; ++j) values[v++] = -0.5 * dt * (Ba(i, j) + Bb(i, j));
    }
  }
  auto height = [&](int node) {
    const State s = StateAt(x, node);
    values[v++] = 1.0;                                       // d/dz
    values[v++] = c2 * s[kH] * std::sin(s[kPhi]);            // d/dphi
    values[v++] = -c2 * std::cos(s[kPhi]);                   // d/dh
  };
  for (int k = 1; k <= nc_; ++k) height(k);
  for (int k = 0; k < nc_; ++k) {
    const double mu = m.friction, half = 0.5 * m.wheelbase;
    const double cone[4][2] = {{1.0, -mu}, {-1.0, -mu}, {1.0, -half}, {-1.0, -half}};
    for (const auto& c : cone) {
      values[v++] = c[0];
      values[v++] = c[1];
    }
  }
  for (int k = nc_ + 1; k <= N; ++k) height(k);
}

// ---- solving -------------------------------------------------------------------------------

BackflipSolution SolveBackflip(const BackflipProblem& p) {
  ValidateBackflipProblem(p, "the backflip problem");
  const BackflipNlp nlp(p);
  Ipopt::SmartPtr<Adapter> adapter = new Adapter(nlp);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetIntegerValue("max_iter", p.max_iterations);
  app->Options()->SetNumericValue("tol", p.tolerance);
  app->Options()->SetIntegerValue("print_level", p.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (p.check_derivatives) app->Options()->SetStringValue("derivative_test", "first-order");
  BackflipSolution out;
  out.contact_intervals = p.contact_intervals;
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(Ipopt::GetRawPtr(adapter));
  out.status = StatusName(status);
  out.success = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (Ipopt::IsValid(app->Statistics()))
    out.iterations = app->Statistics()->IterationCount();
  const std::vector<double>& x = adapter->x_;
  if (x.size() != static_cast<std::size_t>(nlp.num_vars())) return out;  // nothing came back
  out.objective = adapter->objective_;
  out.t_contact = nlp.TContact(x.data());
  out.t_flight = nlp.TFlight(x.data());
  const int N = nlp.intervals();
  double t = 0.0;
  for (int k = 0; k <= N; ++k) {
    out.t.push_back(t);
    out.states.push_back(nlp.StateAt(x.data(), k));
    if (k < N) {
      out.controls.push_back(nlp.ControlAt(x.data(), k));
      t += k < p.contact_intervals ? out.t_contact / p.contact_intervals : out.t_flight / p.flight_intervals;
    }
  }
  std::vector<double> lo, hi, glo, ghi;
  nlp.Bounds(lo, hi, glo, ghi);
  for (std::size_t i = 0; i < adapter->g_.size(); ++i)
    out.max_violation = std::max({out.max_violation, glo[i] - adapter->g_[i], adapter->g_[i] - ghi[i]});
  return out;
}

}  // namespace trajopt
