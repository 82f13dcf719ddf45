// Backflip guideline by trajectory optimization (the paper's simplified model): two point
// masses, the bike (lower) and the boing (upper), joined by a prismatic joint of length h at
// pitch phi, in the sagittal plane. State [x, z, xd, zd, phi, phid, h, hd] (centre of mass,
// pitch positive nose up = backward rotation, joint length), control [hdd, tau, r_w] and,
// on the ground, the normal reaction f_z. Two phases with free durations: ground contact
// (the bike's mass at wheel height; traction r_w within the friction cone and the rear
// motor's limit, a pitch torque tau within what the wheelbase can carry and the boing's joint
// torque limit) and flight (no external force but gravity), from
// standing upright at a forward speed to landing after a full backward rotation. Direct
// collocation (trapezoidal), analytic first derivatives, solved by IPOPT.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/fields.h"

namespace trajopt {

using State = Eigen::Matrix<double, 8, 1>;    ///< x, z, xd, zd, phi, phid, h, hd
using Control = Eigen::Matrix<double, 4, 1>;  ///< hdd, tau, r_w, f_z
enum StateIndex { kX, kZ, kXd, kZd, kPhi, kPhid, kH, kHd };
enum ControlIndex { kHdd, kTau, kRw, kFz };

/// The two-mass model's constants.
struct TwoMassModel {
  double m_lower = 8.0;       ///< bike: frame, fork, wheels [kg]
  double m_upper = 18.0;      ///< boing: both links and the batteries [kg]
  double inertia = 0.65;      ///< the bodies' own pitch inertia about the centre of mass [kg m^2]
  double gravity = 9.81;      ///< [m/s^2]
  double wheelbase = 0.8;     ///< carries a pitch torque up to f_z wheelbase / 2 [m]
  double friction = 1.0;      ///< |r_w| <= friction f_z [-]
  double lower_height = 0.3;  ///< height of the bike's mass with both wheels down [m]
  double h_min = 0.2, h_max = 0.7;  ///< joint length range [m]
  double hd_max = 4.0;        ///< joint speed limit [m/s]
  double hdd_max = 60.0;      ///< joint acceleration limit [m/s^2]
  /// On the ground the couple tau of the wheels' normal forces acts on the bike, which the
  /// model gives no inertia, so the boing's joint must carry it: its torque limit [N m].
  double tau_max = 150.0;
  double rw_max = 100.0;      ///< traction limit: the rear wheel motor's torque over its radius [N]
  double total() const { return m_lower + m_upper; }
};

/// d/dt state; `a` (8x8) and `b` (8x4) get the Jacobians when not null. The same equations
/// hold in both phases (in flight the contact controls are held at 0).
State Dynamics(const TwoMassModel& m, const State& s, const Control& u, Eigen::Matrix<double, 8, 8>* a = nullptr,
               Eigen::Matrix<double, 8, 4>* b = nullptr);
/// Height of the bike's (lower) mass, and its position.
double LowerHeight(const TwoMassModel& m, const State& s);
Eigen::Vector2d LowerPosition(const TwoMassModel& m, const State& s);
Eigen::Vector2d UpperPosition(const TwoMassModel& m, const State& s);
/// Angular momentum about the centre of mass [kg m^2/s].
double AngularMomentum(const TwoMassModel& m, const State& s);

struct BackflipProblem {
  TwoMassModel model;
  int contact_intervals = 25, flight_intervals = 40;
  double speed = 1.5;         ///< forward speed at the start [m/s]
  double h_start = 0.45;      ///< joint length at the start [m]
  double rotation_deg = 360;  ///< backward rotation at landing [deg]
  double min_advance = 0.3;   ///< the bike lands at least this far ahead [m]
  double t_contact_min = 0.1, t_contact_max = 1.5;  ///< [s]
  double t_flight_min = 0.2, t_flight_max = 1.5;    ///< [s]
  double w_hdd = 1e-2, w_tau = 1e-3, w_rw = 1e-3;   ///< effort weights of the objective
  double run_out = 0.4;       ///< guideline only: straight on along the ground after landing [m]
  int max_iterations = 3000;
  double tolerance = 1e-7;
  bool check_derivatives = false;  ///< IPOPT's own first-order derivative test
  int print_level = 0;             ///< IPOPT output (0 quiet .. 12)
};

/// Every setting with its range, unit and doc (YAML keys as in configs/backflip_trajopt.yaml).
common::Fields BackflipFields(BackflipProblem& p);
/// Reads a problem file over `p`; throws common::ConfigError naming the file and the key, and
/// when a relation does not hold (h_min < h_start < h_max, the phase-time ranges).
void LoadBackflipProblem(const std::string& path, BackflipProblem& p);
void ValidateBackflipProblem(const BackflipProblem& p, const std::string& origin);

/// The nonlinear program: variables [T_contact, T_flight, states at the N + 1 nodes,
/// controls of the N intervals]; constraints: collocation defects, contact height at the
/// contact nodes, friction and torque cones, flight clearance, landing height.
class BackflipNlp {
 public:
  explicit BackflipNlp(const BackflipProblem& p);
  int num_vars() const { return n_; }
  int num_constraints() const { return m_; }
  int intervals() const { return nc_ + nf_; }
  int contact_intervals() const { return nc_; }
  void Bounds(std::vector<double>& lo, std::vector<double>& hi, std::vector<double>& glo,
              std::vector<double>& ghi) const;
  void InitialGuess(std::vector<double>& x) const;
  double Objective(const double* x) const;
  void Gradient(const double* x, double* grad) const;
  void Constraints(const double* x, double* g) const;
  /// Jacobian sparsity (row, column), fixed for every x; values in the same order.
  const std::vector<std::pair<int, int>>& JacobianStructure() const { return structure_; }
  void JacobianValues(const double* x, double* values) const;
  State StateAt(const double* x, int node) const;
  Control ControlAt(const double* x, int interval) const;
  double TContact(const double* x) const { return x[0]; }
  double TFlight(const double* x) const { return x[1]; }

 private:
  int StateVar(int node) const { return 2 + 8 * node; }
  int ControlVar(int k) const { return 2 + 8 * (nc_ + nf_ + 1) + 4 * k; }
  double Dt(const double* x, int k) const { return k < nc_ ? x[0] / nc_ : x[1] / nf_; }
  double Effort(const Control& u) const;
  BackflipProblem p_;
  int nc_, nf_, n_, m_;
  std::vector<std::pair<int, int>> structure_;
};

struct BackflipSolution {
  bool success = false;
  std::string status;       ///< IPOPT's, e.g. "Solve_Succeeded", "Infeasible_Problem_Detected"
  int iterations = 0;
  double objective = 0.0;
  double t_contact = 0.0, t_flight = 0.0;  ///< [s]
  std::vector<double> t;                    ///< node times [s]
  std::vector<State> states;                ///< N + 1 nodes
  std::vector<Control> controls;            ///< N intervals
  int contact_intervals = 0;
  double max_violation = 0.0;               ///< largest constraint violation at the answer
};

/// Solves the problem; never throws for a problem IPOPT cannot solve (see status).
BackflipSolution SolveBackflip(const BackflipProblem& p);

}  // namespace trajopt
