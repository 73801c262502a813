#include "coulomb.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace gid {

namespace {
constexpr double kFit = 0.02;   // coulomb.py's FIT
constexpr double kAgree = 0.2;  // coulomb.py's AGREE
double sign(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }
}  // namespace

bool reversal_jump(const std::vector<double>& before, const std::vector<double>& after, double t_before,
                   double t_after, double dt, double z, double& h) {
  const long W = static_cast<long>(before.size()) / 3;
  const double tc = 0.5 * (t_before + static_cast<double>(3 * W - 1) * dt + t_after);
  const double spread = dt * dt * static_cast<double>(W * W - 1) / 12.0;
  Eigen::Matrix<double, 6, 4> X;
  Eigen::Matrix<double, 6, 1> y;
  double noise = 0.0;
  for (int side = 0; side < 2; ++side) {
    const std::vector<double>& s = side == 0 ? before : after;
    const double t0 = side == 0 ? t_before : t_after;
    for (long k = 0; k < 3; ++k) {
      double mean = 0.0;
      for (long i = 0; i < W; ++i) mean += s[k * W + i];
      mean /= static_cast<double>(W);
      const double x = t0 + (static_cast<double>(k * W) + 0.5 * static_cast<double>(W - 1)) * dt - tc;
      const int row = 3 * side + static_cast<int>(k);
      X.row(row) << 1.0, x, x * x + spread, static_cast<double>(side);
      y[row] = mean;
    }
    for (long i = 0; i + 1 < 3 * W; ++i) noise += (s[i + 1] - s[i]) * (s[i + 1] - s[i]);
  }
  const Eigen::Matrix4d N = (X.transpose() * X).inverse();
  const Eigen::Vector4d sol = N * (X.transpose() * y);
  const Eigen::Matrix<double, 6, 1> res = y - X * sol;
  const double misfit = res.squaredNorm() / 2.0;
  const double s2_noise = noise / (2.0 * 2.0 * static_cast<double>(3 * W - 1)) / static_cast<double>(W);
  if (std::abs(sol[3]) < z * std::sqrt(std::max(misfit, s2_noise) * N(3, 3))) return false;
  // the windows must be a quadratic and a step, to kFit of the step or to the noise (coulomb.py)
  if (std::sqrt(misfit) > std::max(kFit * std::abs(sol[3]), z * std::sqrt(s2_noise))) return false;
  h = sol[3];
  return true;
}

ReversalCoulomb::ReversalCoulomb(const Eigen::VectorXd& limit, double coulomb_velocity, double window,
                                 double gap_velocity, double z)
    : limit_(limit), cv_(coulomb_velocity), window_(window), gap_(gap_velocity), z_(z) {
  reset();
}

void ReversalCoulomb::reset() {
  c_ = Eigen::VectorXd::Zero(limit_.size());
  history_.resize(limit_.size(), 0);
  head_ = count_ = 0;
  joints_.assign(static_cast<size_t>(limit_.size()), Joint{});
}

void ReversalCoulomb::step(double t, const Eigen::VectorXd& r, const Eigen::VectorXd& u, const Eigen::VectorXd& qd_r,
                           double dt, Eigen::VectorXd& ff) {
  const long W = std::max(1L, static_cast<long>(std::llround(window_ / dt)));
  if (history_.cols() != 3 * W) {  // the first tick (or a new rate): start the windows again
    history_.setZero(r.size(), 3 * W);
    head_ = count_ = 0;
  }
  if (count_ < 3 * W) {
    history_.col(count_++) = r;
  } else {
    history_.col(head_) = r;  // overwrites the oldest
    head_ = (head_ + 1) % (3 * W);
  }
  const bool full = count_ == 3 * W;
  for (Eigen::Index j = 0; j < qd_r.size(); ++j) {
    Joint& J = joints_[static_cast<size_t>(j)];
    const double v = qd_r[j];
    // outside the gap: the reference and the joint both move, the same way, faster than gap_velocity
    const bool fast = std::abs(v) >= gap_ && std::abs(u[j]) >= gap_ && (u[j] > 0.0) == (v > 0.0);
    if (J.mode == 0) {
      if (!fast && full) {
        J.before.resize(static_cast<size_t>(3 * W));
        for (long i = 0; i < 3 * W; ++i) J.before[static_cast<size_t>(i)] = history_(j, (head_ + i) % (3 * W));
        J.t_before = t - static_cast<double>(3 * W - 1) * dt;
        J.sign_before = sign(v);
        J.mode = 1;
      }
    } else if (J.mode == 1) {
      if (fast) {
        if (sign(v) != J.sign_before) {
          J.after.assign(1, r[j]);
          J.t_after = t;
          J.sign_after = sign(v);
          J.mode = 2;
        } else {
          J.mode = 0;  // slowed down without reversing
        }
      }
    } else {
      J.after.push_back(r[j]);
      if (static_cast<long>(J.after.size()) == 3 * W) {
        double h = 0.0;
        if (reversal_jump(J.before, J.after, J.t_before, J.t_after, dt, z_, h)) {
          const double c = std::min(std::max(c_[j] - h / (J.sign_after - J.sign_before), 0.0), limit_[j]);
          if (J.has_proposal && std::abs(c - J.proposal) <= kAgree * std::max(c, J.proposal)) {
            c_[j] = 0.5 * (c + J.proposal);  // two reversals agree: learnt
            J.has_proposal = false;
          } else {
            J.proposal = c;
            J.has_proposal = true;
          }
        }
        J.mode = 0;
      }
    }
  }
  for (Eigen::Index j = 0; j < qd_r.size(); ++j) ff[j] = c_[j] * std::tanh(qd_r[j] / cv_);
}

}  // namespace gid
