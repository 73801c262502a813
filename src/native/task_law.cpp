#include "task_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace gid {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
constexpr double kAZero = 1e-300;  // gid_pin.control.law.A_ZERO
}

void sample_task_reference(const TaskRef& ref, double t, Vector3d& x, Vector3d& xd, Vector3d& xdd) {
  if (ref.kind == 2) {
    x = ref.center;
    xd.setZero();
    xdd.setZero();
    return;
  }
  const double w = ref.omega, a = w * t + ref.phase, c = std::cos(a), s = std::sin(a), r = ref.radius;
  x = ref.center + r * (c * ref.e1 + s * ref.e2);
  xd = r * w * (-s * ref.e1 + c * ref.e2);
  xdd = -r * w * w * (c * ref.e1 + s * ref.e2);
}

TaskLaw::TaskLaw(const pinocchio::Model& model, pinocchio::FrameIndex frame, const TaskParams& prm,
                 const TaskObjectives& obj)
    : model_(model), data_(model_), frame_(frame), prm_(prm), obj_(obj) {
  const int n = model_.nv;
  neutral_ = pinocchio::neutral(model_);
  zeros_ = VectorXd::Zero(n);
  M_ = MatrixXd::Zero(n, n);
  J6_ = pinocchio::Data::Matrix6x::Zero(6, n);
}

int TaskLaw::evaluate(const VectorXd& q, const VectorXd& u, const Vector3d& x_r, const Vector3d& xd_r,
                      const Vector3d& xdd_r, TaskOut& out) {
  using Ref = Eigen::Ref<const VectorXd>;  // the argument type of libpinocchio's instantiations
  const int n = model_.nv;
  const TaskParams& p = prm_;
  // M (CRBA, both triangles), and the drift M^-1 (C u + G)
  M_ = pinocchio::crba(model_, data_, Ref(q));
  M_.triangularView<Eigen::StrictlyLower>() = M_.transpose().triangularView<Eigen::StrictlyLower>();
  llt_.compute(M_);
  if (llt_.info() != Eigen::Success) {
    out.status = 2;
    return 2;
  }
  nle_ = pinocchio::nonLinearEffects(model_, data_, q, u);
  drift_ = llt_.solve(nle_);
  // the frame: x, J (linear rows, LOCAL_WORLD_ALIGNED), J_dot u (the classical acceleration at u_dot = 0)
  pinocchio::forwardKinematics(model_, data_, Ref(q), Ref(u), Ref(zeros_));
  pinocchio::updateFramePlacements(model_, data_);
  out.x = data_.oMf[frame_].translation();
  const Vector3d jdot_u =
      pinocchio::getFrameClassicalAcceleration(model_, data_, frame_, pinocchio::LOCAL_WORLD_ALIGNED).linear();
  pinocchio::computeJointJacobians(model_, data_, Ref(q));
  J6_.setZero();
  pinocchio::getFrameJacobian(model_, data_, frame_, pinocchio::LOCAL_WORLD_ALIGNED, J6_);
  J_ = J6_.topRows<3>();
  out.e_x = out.x - x_r;
  out.e_xd = J_ * u - xd_r;
  const Vector3d We = p.W * out.e_x;
  out.phi = out.e_x.dot(We);
  out.phi_dot = 2.0 * We.dot(out.e_xd);
  out.A = 2.0 * (J_.transpose() * We);  // (12)
  // J_# = M^-1 J^T (J M^-1 J^T + lambda I)^-1
  Minv_J_t_ = llt_.solve(J_.transpose());
  Matrix3d lam = J_ * Minv_J_t_;
  lam.diagonal().array() += p.jacobian_damping;
  J_sharp_ = Minv_J_t_ * lam.inverse();
  double rho;
  const double quad = -2.0 * out.e_xd.dot(p.W * out.e_xd) - 2.0 * p.a1 * We.dot(out.e_xd) - p.a2 * out.phi;
  if (p.guard == 3) {  // feedforward: w = M^-1 (C + G) + J_# (x_r_ddot - J_dot u), B' (13 without its feedforward)
    w_ = drift_ + J_sharp_ * (xdd_r - jdot_u);
    out.B = quad;
    rho = p.rho_0;
  } else {  // as printed: B of (13)
    w_ = zeros_;
    out.B = quad - 2.0 * We.dot(jdot_u - J_ * drift_ - xdd_r);
    rho = 0.0;
  }
  // the DSGI (22)
  const double nrm2 = out.A.squaredNorm();
  if (p.scaling == 2 && rho == 0.0) {
    out.A_s = nrm2 <= kAZero ? VectorXd::Zero(n) : VectorXd(out.A / nrm2);
  } else if (p.scaling == 2) {
    out.A_s = out.A / (nrm2 + rho);
  } else {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += std::pow(std::abs(out.e_xd[i]), p.p);
    const double den = nrm2 + s + rho;
    out.A_s = den <= kAZero ? VectorXd::Zero(n) : VectorXd(out.A / den);
  }
  // the objectives: the potentials' accelerations (a_pot), the damping's (a_damp), and their measures
  out.x_coords.resize(n);
  pinocchio::difference(model_, neutral_, q, out.x_coords);
  const VectorXd& xc = out.x_coords;
  a_pot_ = zeros_;
  bool any_pot = false;
  if (obj_.posture) {
    a_pot_ -= obj_.posture_weight * (xc - obj_.nominal);
    out.posture_value = (xc - obj_.nominal).norm();
    any_pot = true;
  }
  if (obj_.limits) {
    const double d0 = obj_.activation;
    double smallest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      const double lo = obj_.lower[j], hi = obj_.upper[j];
      if (!(std::isfinite(lo) && std::isfinite(hi))) continue;
      smallest = std::min(smallest, std::min(xc[j] - lo, hi - xc[j]));
      double g = 0.0;
      const double sides[2] = {xc[j] - lo, hi - xc[j]};
      const double sign[2] = {1.0, -1.0};
      for (int s = 0; s < 2; ++s) {
        if (sides[s] < d0) {
          const double d = std::max(sides[s], obj_.floor);
          g += sign[s] * (-(1.0 / d - 1.0 / d0) / (d * d));
        }
      }
      a_pot_[j] -= obj_.limits_weight * g;
    }
    out.limits_value = smallest;
    any_pot = true;
  }
  a_damp_ = -obj_.damping_weight * u;
  out.damping_value = 0.5 * u.dot(M_ * u);
  // y = -J_# D_x e_x_dot + N a_damp + N_k a_pot
  out.y = -J_sharp_ * (p.task_damping * out.e_xd) + (a_damp_ - J_sharp_ * (J_ * a_damp_));
  if (any_pot && a_pot_.cwiseAbs().maxCoeff() > 0.0) {
    Matrix3d jj = J_ * J_.transpose();
    jj.diagonal().array() += p.jacobian_damping;
    const MatrixXd J_pinv = J_.transpose() * jj.inverse();
    out.y += a_pot_ - J_pinv * (J_ * a_pot_);
  }
  // tau = w + A_s^+ B + P y with P = I - A^+ A (16)
  VectorXd Py = out.y;
  if (nrm2 > kAZero) Py -= out.A * (out.A.dot(out.y) / nrm2);
  out.tau = w_ + out.A_s * out.B + Py;
  out.F = M_ * out.tau;
  out.qd_r = J_sharp_ * xd_r;
  out.status = 0;
  return 0;
}

}  // namespace gid
