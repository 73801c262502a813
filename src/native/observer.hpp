// The compensation of gid_pin/control/compensation in C++: the URDF's friction in the model and the
// generalized-momentum observer (observer.py), in one call per tick, with the same arithmetic order
// as the Python mechanisms.
#pragma once

#include <memory>

#include <Eigen/Core>

#include <pinocchio/multibody.hpp>

#include "coulomb.hpp"

namespace gid {

using Eigen::MatrixXd;
using Eigen::VectorXd;

class Observer {
 public:
  // gain: K_O [1/s]; filter: the bandwidth of the low pass on r [1/s] (<= 0: none); viscous, coulomb and
  // coulomb_velocity: ModelFriction (all zero: no friction term).
  Observer(const pinocchio::Model& model, double gain, double filter, const VectorXd& viscous,
           const VectorXd& coulomb, double coulomb_velocity);

  // The Coulomb friction learnt at the reversals of qd_r (coulomb.py's ReversalCoulomb after this observer).
  void learn_coulomb(const VectorXd& limit, double window, double gap_velocity, double z);

  void reset(const VectorXd& q0, const VectorXd& u0);

  // The declared Coulomb friction's velocity: qd_r (true; friction.py's ModelFriction on="reference") or u.
  void set_coulomb_on_reference(bool on) { coulomb_ref_ = on; }

  // One tick: F_out = F_in + f(u, qd_r) - r_f (+ the learnt Coulomb feedforward on qd_r), and what the next tick
  // integrates.  Returns 0, or 1 where F_out is not finite (nothing of the state is kept then).
  // A late tick: the last step's interval lasted h [s] more than the dt it was told (the robot's clock jumped over
  // lost periods, the command held); the next step integrates the held torque over dt + h.
  void elapse(double h) {
    if (has_pending_ && h > 0.0) pending_dt_ += h;
  }
  int step(double t, const VectorXd& q, const VectorXd& u, const VectorXd& qd_r, double dt, const VectorXd& F_in,
           VectorXd& F_out);

  const VectorXd& r() const { return r_; }
  const VectorXd& r_f() const { return rf_; }
  const ReversalCoulomb* coulomb() const { return learnt_.get(); }
  // The force bound of the binding's check (the watchdog's; +inf where there is none), and its output buffer.
  void set_bound(const VectorXd& bound) { bound_ = bound; }
  const VectorXd& bound() const { return bound_; }
  VectorXd& out_buffer() { return out_; }
  const VectorXd& feedforward() const { return ff_; }
  int nv() const { return model_.nv; }
  int nq() const { return model_.nq; }

 private:
  pinocchio::Model model_;
  pinocchio::Data data_;
  double gain_, filter_, cv_;
  VectorXd viscous_, coulomb_;
  bool friction_;
  bool coulomb_ref_ = false;
  VectorXd p0_, integral_, r_, rf_, n_, pending_, f_, u_prev_, ff_;
  std::unique_ptr<ReversalCoulomb> learnt_;
  VectorXd bound_, out_;
  MatrixXd M_, M_prev_;
  double pending_dt_ = 0.0;
  bool has_pending_ = false;
};

}  // namespace gid
