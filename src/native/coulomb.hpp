// ReversalCoulomb of gid_pin/control/compensation/coulomb.py in C++: Coulomb friction learnt from the jump of
// the observer's residual across each reversal of the reference velocity, with the same arithmetic order.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace gid {

class ReversalCoulomb {
 public:
  // limit: the effort limits (c_hat's bound); coulomb_velocity: v_c of the feedforward's tanh; window [s],
  // gap_velocity, z: as coulomb.py.
  ReversalCoulomb(const Eigen::VectorXd& limit, double coulomb_velocity, double window, double gap_velocity,
                  double z);

  void reset();

  // This tick's residual r (at the joints' velocity u) joins the windows (a reversal's fit is made where its windows are full); ff is then
  // c_hat tanh(qd_r / v_c).
  void step(double t, const Eigen::VectorXd& r, const Eigen::VectorXd& u, const Eigen::VectorXd& qd_r, double dt,
            Eigen::VectorXd& ff);

  const Eigen::VectorXd& c() const { return c_; }

 private:
  struct Joint {
    int mode = 0;  // 0 moving, 1 in a reversal's gap, 2 collecting the windows after it
    std::vector<double> before, after;
    double t_before = 0.0, t_after = 0.0, sign_before = 0.0, sign_after = 0.0;
    bool has_proposal = false;  // the c that the last reversal's fit proposed, not yet confirmed
    double proposal = 0.0;
  };
  Eigen::VectorXd limit_, c_;
  double cv_, window_, gap_, z_;
  Eigen::MatrixXd history_;  // the residual of the last 3 W ticks, a ring: column (head_ + i) % 3W is the i-th oldest
  long head_ = 0, count_ = 0;
  std::vector<Joint> joints_;
};

// The step h of r = a + b tau + d tau^2 + h H(tau) fitted to a reversal's 3 + 3 windows (coulomb.reversal_jump);
// false where |h| is below z standard errors.
bool reversal_jump(const std::vector<double>& before, const std::vector<double>& after, double t_before,
                   double t_after, double dt, double z, double& h);

}  // namespace gid
