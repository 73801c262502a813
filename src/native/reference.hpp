// References sampled in C++, for the two kinds with a closed form: the same arithmetic, in the same
// order, as gid_pin/reference/trajectories.py (Sinusoid._sinusoid and PaperRPReference.__call__), so the
// samples are the Python ones bit for bit (both call the C library's sin and cos).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace gid {

struct RefSpec {
  int kind = 0;          // 0: none (Python samples the reference), 1: Sinusoid, 2: PaperRPReference
  Eigen::MatrixXd table;  // Sinusoid: rows offset, amplitude, omega, phase, amplitude omega, -amplitude omega^2
  double l = 1.0;        // PaperRPReference: l of (115)
};

inline void sample_reference(const RefSpec& r, double t, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                             Eigen::VectorXd& qdd) {
  if (r.kind == 1) {
    const Eigen::Index n = r.table.cols();
    q.resize(n);
    qd.resize(n);
    qdd.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double arg = r.table(2, i) * t + r.table(3, i);
      const double s = std::sin(arg);
      q[i] = r.table(0, i) + r.table(1, i) * s;
      qd[i] = r.table(4, i) * std::cos(arg);
      qdd[i] = r.table(5, i) * s;
    }
  } else {  // (114)-(115)
    const double pi = 3.141592653589793;  // math.pi
    const double w = pi / 6.0;
    const double th = pi * std::sin(w * t);
    const double thd = pi * w * std::cos(w * t);
    const double thdd = -pi * w * w * std::sin(w * t);
    const double s = std::sin(th), c = std::cos(th);
    q.resize(2);
    qd.resize(2);
    qdd.resize(2);
    q << th, 2.0 * r.l * (1.0 - 0.5 * c);
    qd << thd, r.l * s * thd;
    qdd << thdd, r.l * (c * thd * thd + s * thdd);
  }
}

}  // namespace gid
