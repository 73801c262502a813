// The task-space law of gid_pin/control/task/controller.py (TaskSpaceGIDController.__call__) in C++, with its
// native objectives (a posture, the joint-limit barrier, the self-motion's damping).
//
// The same numbers as the Python law, one paper object at a time (gid_pin/control/task/law.py names each):
// A = 2 e_x^T W J (12), B or the feedforward guard's B' (13), the DSGI (22), P = I - A^+ A (16), the
// dynamically consistent inverse J_# and the projectors N = I - J_# J (the damping's), N_k = I - J^+ J
// (the potentials'), tau = w + A_s^+ B + P y, F = M tau (4).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <pinocchio/multibody.hpp>

namespace gid {

struct TaskParams {
  double a1 = 30.0, a2 = 200.0, p = 4.0;
  int scaling = 2;  // 0 p_power, 2 none
  double rho_0 = 1e-10;
  double task_damping = 20.0;  // D_x [1/s]
  int guard = 3;               // 0 none, 3 feedforward
  double jacobian_damping = 1e-8;
  Eigen::Matrix3d W = Eigen::Matrix3d::Identity();
};

// The native objectives: at most one posture, one joint-limit barrier; the damping weights summed.
struct TaskObjectives {
  bool posture = false;
  Eigen::VectorXd nominal;
  double posture_weight = 0.0;
  bool limits = false;
  Eigen::VectorXd lower, upper;  // +-inf where a joint has no limit
  double limits_weight = 0.0, activation = 0.3, floor = 1e-3;
  double damping_weight = 0.0;
};

struct TaskOut {
  Eigen::VectorXd tau, F, A, A_s, y, qd_r, x_coords;
  Eigen::Vector3d x, e_x, e_xd;
  double B = 0.0, phi = 0.0, phi_dot = 0.0;
  double posture_value = 0.0, limits_value = 0.0, damping_value = 0.0;
  int status = 0;  // 0 ok, 2 M not positive definite
};

// A path sampled in C++ (gid_pin.reference.task's Circle and Hold, with an Offset folded into the centre).
struct TaskRef {
  int kind = 0;  // 0 none (the caller samples it), 1 circle, 2 hold
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), e1 = Eigen::Vector3d::Zero(), e2 = Eigen::Vector3d::Zero();
  double radius = 0.0, omega = 0.0, phase = 0.0;
};

// x_r, x_r_dot, x_r_ddot of the path at t (Circle.__call__: x = c + r (cos a e1 + sin a e2), a = omega t + phase).
void sample_task_reference(const TaskRef& ref, double t, Eigen::Vector3d& x, Eigen::Vector3d& xd,
                           Eigen::Vector3d& xdd);

class TaskLaw {
 public:
  TaskLaw(const pinocchio::Model& model, pinocchio::FrameIndex frame, const TaskParams& prm,
          const TaskObjectives& obj);

  // The law at (q, u) against the reference sample (x_r, xd_r, xdd_r).  Returns out.status.
  int evaluate(const Eigen::VectorXd& q, const Eigen::VectorXd& u, const Eigen::Vector3d& x_r,
               const Eigen::Vector3d& xd_r, const Eigen::Vector3d& xdd_r, TaskOut& out);

  int nv() const { return model_.nv; }
  int nq() const { return model_.nq; }
  long nframes() const { return static_cast<long>(model_.nframes); }

 private:
  pinocchio::Model model_;
  pinocchio::Data data_;
  pinocchio::FrameIndex frame_;
  TaskParams prm_;
  TaskObjectives obj_;
  Eigen::VectorXd neutral_, zeros_, nle_, drift_, a_pot_, a_damp_, w_;
  Eigen::MatrixXd M_, Minv_J_t_, J_, J_sharp_;
  pinocchio::Data::Matrix6x J6_;  // the type of libpinocchio's getFrameJacobian instantiation
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace gid
