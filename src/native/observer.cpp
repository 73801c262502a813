#include "observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pinocchio_calls.hpp"

namespace gid {

Observer::Observer(const pinocchio::Model& model, double gain, double filter, const VectorXd& viscous,
                   const VectorXd& coulomb, double coulomb_velocity)
    : model_(model), data_(model_), gain_(gain), filter_(filter), cv_(coulomb_velocity), viscous_(viscous),
      coulomb_(coulomb) {
  const int n = model_.nv;
  friction_ = viscous_.cwiseAbs().maxCoeff() > 0.0 || coulomb_.cwiseAbs().maxCoeff() > 0.0;
  p0_ = integral_ = r_ = rf_ = n_ = pending_ = f_ = u_prev_ = ff_ = out_ = VectorXd::Zero(n);
  bound_ = VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  M_ = M_prev_ = MatrixXd::Zero(n, n);
}

void Observer::learn_coulomb(const VectorXd& limit, double window, double gap_velocity, double z) {
  learnt_ = std::make_unique<ReversalCoulomb>(limit, cv_, window, gap_velocity, z);
}

void Observer::reset(const VectorXd& q0, const VectorXd& u0) {
  if (learnt_) learnt_->reset();
  ff_.setZero();
  mass_matrix(model_, data_, q0, M_);
  p0_ = M_ * u0;
  M_prev_ = M_;
  u_prev_ = u0;
  integral_.setZero();
  r_.setZero();
  rf_.setZero();
  has_pending_ = false;
}

int Observer::step(double t, const VectorXd& q, const VectorXd& u, const VectorXd& qd_r, double dt,
                   const VectorXd& F_in, VectorXd& F_out) {
  const Eigen::Index n = u.size();
  mass_matrix(model_, data_, q, M_);
  if (has_pending_)  // (tau - n + r) dt of the last tick, and int M_dot u dt = (M_k - M_k-1) u_bar
    integral_ = integral_ + pending_ * pending_dt_ + (M_ - M_prev_) * (0.5 * (u + u_prev_));
  r_ = gain_ * (M_ * u - p0_ - integral_);
  nonlinear_effects(model_, data_, q, u, n_);
  M_prev_ = M_;
  u_prev_ = u;
  if (filter_ > 0.0)  // over the interval since the last tick (its dt, and a late tick's rest: elapse)
    rf_ = rf_ + std::min(1.0, filter_ * (has_pending_ ? pending_dt_ : dt)) * (r_ - rf_);
  else
    rf_ = r_;
  F_out = F_in;
  if (friction_)
    for (Eigen::Index i = 0; i < n; ++i) {
      f_[i] = viscous_[i] * u[i] + coulomb_[i] * std::tanh((coulomb_ref_ ? qd_r[i] : u[i]) / cv_);
      F_out[i] += f_[i];
    }
  F_out -= rf_;
  if (learnt_) {
    learnt_->step(t, r_, u, qd_r, dt, ff_);
    F_out += ff_;
  }
  if (!F_out.allFinite()) return 1;
  // what the next tick integrates: the rigid-body torque commanded (the total without the friction, declared
  // and learnt) - n + r
  pending_ = F_out;
  if (friction_ && learnt_)
    pending_ -= f_ + ff_;
  else if (friction_)
    pending_ -= f_;
  else if (learnt_)
    pending_ -= ff_;
  pending_ = pending_ - n_ + r_;
  pending_dt_ = dt;
  has_pending_ = true;
  return 0;
}

}  // namespace gid
