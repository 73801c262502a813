// The law (111) with the closed-form gain (56) and the reference internal dynamics (41), in C++.
//
// The same numbers as gid_pin/control/fastlaw.py (_kernel), from the same two Pinocchio calls:
// nonLinearEffects(q, u) = C(q, u) u + G(q), and computeRNEADerivatives(q, u_r, 0), which gives
// C_m = 1/2 dtau/dv (57), M = dtau/da and, in data.tau, C(q, u_r) u_r + G(q).  Each step below names
// the paper's equation; the comments of fastlaw._kernel explain the guards and readings.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <pinocchio/multibody.hpp>

namespace gid {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The scalar parameters, in the order of fastlaw.kernel_parameters.
struct LawParams {
  double a1, a2, p;
  int scaling;  // 0 p_power, 1 squared, 2 none
  double beta, h;
  bool projected, desired, ref_ccgi;
  double a_zero, sing_tol;
  int guard;  // 0 none, 1 floor, 2 error_damping, 3 feedforward, 4 handoff
  double rho_0, kappa, epsilon, kp, kd;
};

// What one evaluation returns (the fields of gid_pin.control.control_step.ControlStep).
struct LawOut {
  VectorXd tau, F, u_r_dot, A, A_s, e_u, e_q, u_r, q_r, qd_r;
  MatrixXd X;
  double B = 0, phi = 0, phi_dot = 0;
  bool damped = false;
  int status = 0;  // 0 ok, 1 P~ singular (c = 1 or 2), 2 M not positive definite, 3/4/5 q/u/u_r not finite
};

class Law {
 public:
  Law(const pinocchio::Model& model, bool flat, const LawParams& prm, const MatrixXd& Q);

  // Evaluate the law at (q, u, u_r_state) against the reference sample (q_r, qd_r, qdd_r).
  // q has size nq, the rest nv.  Returns out.status.
  int evaluate(const VectorXd& q, const VectorXd& u, const VectorXd& u_r_state, const VectorXd& q_r,
               const VectorXd& qd_r, const VectorXd& qdd_r, LawOut& out);

  // The two Pinocchio calls alone (what the benchmark's C++ floor times).
  void pinocchio_calls(const VectorXd& q, const VectorXd& u, const VectorXd& u_r);

  const pinocchio::Model& model() const { return model_; }
  pinocchio::Data& data() { return data_; }
  int nv() const { return model_.nv; }
  bool flat() const { return flat_; }
  const VectorXd& neutral() const { return neutral_; }

 private:
  pinocchio::Model model_;
  pinocchio::Data data_;
  bool flat_;
  LawParams prm_;
  MatrixXd Q_;
  VectorXd neutral_, zeros_, nle_u_, qconf_r_;
  MatrixXd dq_, dv_, M_, Z_, R_;
  // row-major: the solves run along rows of S (every column at once), the Cholesky along rows of L
  Eigen::Matrix<double, -1, -1, Eigen::RowMajor> S_, L_;
  VectorXd dq_vec_, w_, y_, aR_, Ra_, a_;
};

// X solving P~ X + X P~ = -R, P~ = I - c A^T A / |A|^2 (the closed form of law.nullprojected_gain).
int closed_form_gain(const VectorXd& A, double nrm2, double c, const MatrixXd& R, double a_zero, double sing_tol,
                     VectorXd& a, VectorXd& aR, VectorXd& Ra, MatrixXd& X);

}  // namespace gid
