#include "law.hpp"

#include <algorithm>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace gid {

Law::Law(const pinocchio::Model& model, bool flat, const LawParams& prm, const MatrixXd& Q)
    : model_(model), data_(model_), flat_(flat), prm_(prm), Q_(Q) {
  const int n = model_.nv;
  neutral_ = pinocchio::neutral(model_);
  zeros_ = VectorXd::Zero(n);
  nle_u_.resize(n);
  qconf_r_.resize(model_.nq);
  dq_ = MatrixXd::Zero(n, n);
  dv_ = MatrixXd::Zero(n, n);
  M_ = MatrixXd::Zero(n, n);
  S_.resize(n, n + 2);
  Z_.resize(n, n);
  R_.resize(n, n);
  L_ = MatrixXd::Zero(n, n);
  dq_vec_.resize(n);
  w_.resize(n);
  y_.resize(n);
  aR_.resize(n);
  Ra_.resize(n);
  a_.resize(n);
}

void Law::pinocchio_calls(const VectorXd& q, const VectorXd& u, const VectorXd& u_r) {
  nle_u_ = pinocchio::nonLinearEffects(model_, data_, q, u);
  pinocchio::computeRNEADerivatives(model_, data_, q, u_r, zeros_, dq_, dv_, M_);
}

int closed_form_gain(const VectorXd& A, double nrm2, double c, const MatrixXd& R, double a_zero, double sing_tol,
                     VectorXd& a, VectorXd& aR, VectorXd& Ra, MatrixXd& X) {
  const Eigen::Index n = A.size();
  X.resize(n, n);
  if (nrm2 <= a_zero) {
    X = -0.5 * R;
    return 0;
  }
  if (std::abs(1.0 - c) < sing_tol || std::abs(2.0 - c) < sing_tol) {
    X.setZero();
    return 1;
  }
  a = A / std::sqrt(nrm2);
  aR.setZero();
  Ra.setZero();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      aR[j] += a[i] * R(i, j);
      Ra[i] += R(i, j) * a[j];
    }
  double aRa = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) aRa += a[i] * Ra[i];
  const double mixed = 1.0 / (2.0 - c) - 0.5;
  const double corner = (0.5 - 2.0 / (2.0 - c) + 1.0 / (2.0 * (1.0 - c))) * aRa;
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      X(i, j) = -(0.5 * R(i, j) + mixed * (a[i] * aR[j] + Ra[i] * a[j]) + corner * a[i] * a[j]);
  return 0;
}

static inline double dot(const VectorXd& a, const VectorXd& b) {
  double acc = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) acc += a[i] * b[i];
  return acc;
}

int Law::evaluate(const VectorXd& q, const VectorXd& u, const VectorXd& u_r_state, const VectorXd& q_r,
                  const VectorXd& qd_r, const VectorXd& qdd_r, LawOut& out) {
  const LawParams& p = prm_;
  const int n = model_.nv;
  const bool ff = p.guard >= 3;
  // the state first: Pinocchio and the Cholesky solve would turn a non-finite q into a misleading status
  if (!q.allFinite()) return out.status = 3;
  if (!u.allFinite()) return out.status = 4;
  if (!u_r_state.allFinite()) return out.status = 5;
  // e_q (5): q - q_r, in the tangent space where the configuration is not the coordinates
  if (flat_) {
    out.e_q = q - q_r;
  } else {
    pinocchio::integrate(model_, neutral_, q_r, qconf_r_);
    out.e_q.resize(n);
    pinocchio::difference(model_, qconf_r_, q, out.e_q);
  }
  out.q_r = q_r;
  out.qd_r = qd_r;
  out.u_r = p.desired ? qd_r : u_r_state;
  const VectorXd& e_q = out.e_q;
  const VectorXd& u_r = out.u_r;
  const VectorXd e_qd = u - qd_r;
  out.e_u = u - u_r;
  const VectorXd& e_u = out.e_u;

  pinocchio_calls(q, u, u_r);  // nle(q, u); RNEA derivatives at (q, u_r, 0): data.tau, C_m, M
  M_.triangularView<Eigen::StrictlyLower>() = M_.transpose().triangularView<Eigen::StrictlyLower>();
  const VectorXd& nle_r = data_.tau;

  // M^-1 [C+G at u, C+G at u_r, C_m]: Cholesky M = L L^T (row by row), then two triangular solves per
  // column: the loops of fastlaw._cholesky and fastlaw._kernel, so both paths sum in the same order
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      double acc = M_(i, j);
      for (int k = 0; k < j; ++k) acc -= L_(i, k) * L_(j, k);
      if (i == j) {
        if (!(acc > 0.0)) {
          out.status = 2;
          return 2;
        }
        L_(i, i) = std::sqrt(acc);
      } else {
        L_(i, j) = acc / L_(j, j);
      }
    }
  S_.col(0) = nle_u_;
  S_.col(1) = nle_r;
  S_.rightCols(n) = 0.5 * dv_;  // C_m (57)
  // forward L y = b, then backward L^T x = y, a row at a time over every column: each element sees the
  // same operations in the same order as a column-by-column solve (fastlaw._kernel runs these loops too)
  const int m = n + 2;
  for (int i = 0; i < n; ++i) {
    double* Si = &S_(i, 0);
    for (int k = 0; k < i; ++k) {
      const double l = L_(i, k);
      const double* Sk = &S_(k, 0);
      for (int c = 0; c < m; ++c) Si[c] -= l * Sk[c];
    }
    const double d = L_(i, i);
    for (int c = 0; c < m; ++c) Si[c] /= d;
  }
  for (int i = n - 1; i >= 0; --i) {
    double* Si = &S_(i, 0);
    for (int k = i + 1; k < n; ++k) {
      const double l = L_(k, i);
      const double* Sk = &S_(k, 0);
      for (int c = 0; c < m; ++c) Si[c] -= l * Sk[c];
    }
    const double d = L_(i, i);
    for (int c = 0; c < m; ++c) Si[c] /= d;
  }

  VectorXd& A = out.A;
  A = 2.0 * e_q;  // (12)
  const double nrm2 = dot(A, A);
  const double ee = 0.25 * nrm2;
  for (int i = 0; i < n; ++i) dq_vec_[i] = S_(i, 0) + qdd_r[i];
  double B;
  if (ff)  // B' of the error dynamics (guards.error_controls_load)
    B = -2.0 * dot(e_qd, e_qd) - 2.0 * p.a1 * dot(e_q, e_qd) - p.a2 * ee;
  else  // (13)
    B = -2.0 * dot(e_qd, e_qd) + 2.0 * dot(e_q, dq_vec_) - 2.0 * p.a1 * dot(e_q, e_qd) - p.a2 * ee;

  double rho = p.guard == 0 ? 0.0 : (p.guard == 2 ? p.kappa * std::sqrt(nrm2) : p.rho_0);
  // DSGI (22)
  double den;
  if (p.scaling == 2) {
    den = nrm2 + rho > p.a_zero ? nrm2 + rho : 0.0;
  } else {
    double sum_p = 0.0;
    for (int i = 0; i < n; ++i) {
      const double x = std::abs(e_u[i]);
      sum_p += p.p == 4.0 ? x * x * x * x : std::pow(x, p.p);
    }
    den = nrm2 + (p.scaling == 0 ? sum_p : std::pow(sum_p, 2.0 / p.p)) + rho;
  }
  VectorXd& A_s = out.A_s;
  if (den > p.a_zero)
    A_s = A / den;
  else
    A_s = VectorXd::Zero(n);

  const VectorXd A_dot = 2.0 * e_qd;
  const bool zero = nrm2 <= p.a_zero;
  const bool damped = std::sqrt(nrm2) < p.beta;
  double k, s, r, c;
  if (damped) {  // (109)
    k = 1.0 / (p.beta * p.beta);
    s = k;
    r = 0.0;
    c = p.h * nrm2 / (p.beta * p.beta);
  } else if (zero) {
    k = s = r = 0.0;
    c = p.h;
  } else {
    k = 1.0 / nrm2;
    s = k;
    r = 2.0 * dot(A, A_dot) / (nrm2 * nrm2);
    c = p.h;
  }
  // R = P_dot + P_L Q - 4 P_L M^-1 C_m (56), from outer products
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) Z_(i, j) = ff ? Q_(i, j) : Q_(i, j) - 4.0 * S_(i, 2 + j);
  for (int j = 0; j < n; ++j) {
    double g = 0.0;
    for (int i = 0; i < n; ++i) g += A[i] * Z_(i, j);
    w_[j] = k * g - r * A[j] + s * A_dot[j];
  }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) R_(i, j) = Z_(i, j) - A[i] * w_[j] - s * A_dot[i] * A[j];
  out.status = closed_form_gain(A, nrm2, c, R_, p.a_zero, p.sing_tol, a_, aR_, Ra_, out.X);
  const MatrixXd& X = out.X;

  const double inv_nrm2 = zero ? 0.0 : 1.0 / nrm2;
  const double inv_g = nrm2 + rho > p.a_zero ? 1.0 / (nrm2 + rho) : 0.0;
  const double inv_p = (p.guard == 1 || p.guard == 2) ? inv_g : inv_nrm2;
  double sigma = 1.0;
  if (p.guard == 4) {  // guards.handoff_weight
    const double sh = std::min(std::max((std::sqrt(ee) - p.epsilon) / p.epsilon, 0.0), 1.0);
    sigma = sh * sh * (3.0 - 2.0 * sh);
  }
  const VectorXd& yin = ff ? e_qd : u;
  for (int i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int j = 0; j < n; ++j) acc += X(i, j) * yin[j];
    y_[i] = acc;  // y = K e_qd on the error dynamics, K u as printed
  }
  const double proj = p.projected ? inv_p * dot(A, y_) : 0.0;
  VectorXd& tau = out.tau;
  tau.resize(n);
  for (int i = 0; i < n; ++i) {
    tau[i] = A_s[i] * B + y_[i] - A[i] * proj;  // (111): A_s^+ B + P X u
    if (p.guard == 4) tau[i] = sigma * tau[i] + (1.0 - sigma) * (-p.kd * e_qd[i] - p.kp * e_q[i]);
    if (ff) tau[i] += S_(i, 0) + qdd_r[i];  // F = M (qdd_r + tau') + C + G
  }
  out.F.resize(n);
  for (int i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int j = 0; j < n; ++j) acc += M_(i, j) * tau[j];
    out.F[i] = acc;  // (4)
  }

  VectorXd& u_r_dot = out.u_r_dot;
  u_r_dot.resize(n);
  if (p.desired) {
    u_r_dot = qdd_r;
  } else {  // (41)
    const VectorXd e_r = u_r - qd_r;
    double B_r;
    const VectorXd& yrin = ff ? e_r : u_r;
    if (ff) {
      B_r = -2.0 * dot(e_r, e_r) - 2.0 * p.a1 * dot(e_q, e_r) - p.a2 * ee;
    } else {
      for (int i = 0; i < n; ++i) dq_vec_[i] = S_(i, 1) + qdd_r[i];
      B_r = -2.0 * dot(e_r, e_r) + 2.0 * dot(e_q, dq_vec_) - 2.0 * p.a1 * dot(e_q, e_r) - p.a2 * ee;
    }
    for (int i = 0; i < n; ++i) {
      double acc = 0.0;
      for (int j = 0; j < n; ++j) acc += X(i, j) * yrin[j];
      y_[i] = acc;
    }
    const double proj_r = p.projected ? inv_p * dot(A, y_) : 0.0;
    for (int i = 0; i < n; ++i) {
      const double a_inv = p.ref_ccgi ? A[i] * (p.guard == 0 ? inv_nrm2 : inv_g) : A_s[i];
      if (ff) {
        double t_r = a_inv * B_r + y_[i] - A[i] * proj_r;
        if (p.guard == 4) t_r = sigma * t_r + (1.0 - sigma) * (-p.kd * e_r[i] - p.kp * e_q[i]);
        u_r_dot[i] = qdd_r[i] + t_r;
      } else {
        u_r_dot[i] = -S_(i, 1) + a_inv * B_r + y_[i] - A[i] * proj_r;
      }
    }
  }
  out.B = B;
  out.damped = damped;
  out.phi = ee;
  out.phi_dot = 2.0 * dot(e_q, e_qd);
  return out.status;
}

}  // namespace gid
