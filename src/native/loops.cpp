#include "loops.hpp"

#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "pinocchio_calls.hpp"

namespace gid {

void LogView::add(long row, double time, const VectorXd& q_, const VectorXd& u_, const LawOut& s,
                  const VectorXd& F_) {
  t[row] = time;
  for (int i = 0; i < nq; ++i) q[row * nq + i] = q_[i];
  double eu2 = 0.0, real = 0.0;
  for (int i = 0; i < nv; ++i) {
    const long j = row * nv + i;
    u[j] = u_[i];
    u_r[j] = s.u_r[i];
    q_r[j] = s.q_r[i];
    qd_r[j] = s.qd_r[i];
    F[j] = F_[i];
    e_q[j] = s.e_q[i];
    eu2 += s.e_u[i] * s.e_u[i];
    real += s.A[i] * s.A_s[i];
  }
  phi[row] = s.phi;
  e_u_norm[row] = std::sqrt(eu2);
  realisation[row] = real;
}

void RefView::get(long row, VectorXd& q, VectorXd& qd, VectorXd& qdd) const {
  const double* r = data + row * 3 * nv;
  q = Eigen::Map<const VectorXd>(r, nv);
  qd = Eigen::Map<const VectorXd>(r + nv, nv);
  qdd = Eigen::Map<const VectorXd>(r + 2 * nv, nv);
}

bool state_ok(const VectorXd& q, const VectorXd& u, const VectorXd& u_r, double threshold) {
  // the comparisons fail on NaN, as in simulate._state_problem
  for (Eigen::Index i = 0; i < u.size(); ++i)
    if (!(std::abs(u[i]) <= threshold) || !(std::abs(u_r[i]) <= threshold)) return false;
  return std::isfinite(q.squaredNorm());
}

LoopStop rk4(Law& law, const pinocchio::Model& plant, pinocchio::Data& pd, VectorXd& q, VectorXd& u, VectorXd& u_r,
             const double* times, const RefView& ref, long k0, long k1, long log_every, double threshold,
             LogView& log, long row, VectorXd& q_bad, VectorXd& u_bad, VectorXd& ur_bad) {
  LoopStop stop;
  const int nv = law.nv();
  LawOut s;
  VectorXd qr(nv), qdr(nv), qddr(nv), a1(nv), a2(nv), a3(nv), a4(nv), r1(nv), r2(nv), r3(nv), r4(nv);
  VectorXd v2(nv), v3(nv), v4(nv), dv(nv), qs(q.size()), us(nv), urs(nv), q_new(q.size()), u_new(nv), ur_new(nv);
  for (long k = k0; k < k1; ++k) {
    const long b = k - k0;
    const double t = times[b], h = times[b + 1] - t;
    // stage (t_s, qs, us, urs) -> (F, acceleration, u_r_dot); false where the law fails
    auto stage = [&](double t_s, long ref_row, const VectorXd& qq, const VectorXd& uu, const VectorXd& rr,
                     VectorXd& acc, VectorXd& rdot) {
      ref.get(ref_row, qr, qdr, qddr);
      if (law.evaluate(qq, uu, rr, qr, qdr, qddr, s) != 0) {  // stop at step k, its start state kept
        stop.code = LOOP_LAW;
        stop.law_status = s.status;
        stop.t_fail = t_s;
        stop.k = k;
        stop.rows = row;
        return false;
      }
      gid::aba(plant, pd, qq, uu, s.F, acc);
      rdot = s.u_r_dot;
      return true;
    };
    if (!stage(t, 2 * b, q, u, u_r, a1, r1)) return stop;
    if (k % log_every == 0) log.add(row++, t, q, u, s, s.F);
    // stage 2
    dv = (h / 2) * u;
    gid::integrate(plant, q, dv, qs);
    us = u + (h / 2) * a1;
    urs = u_r + (h / 2) * r1;
    v2 = us;
    if (!stage(t + h / 2, 2 * b + 1, qs, us, urs, a2, r2)) return stop;
    dv = (h / 2) * v2;
    gid::integrate(plant, q, dv, qs);
    us = u + (h / 2) * a2;
    urs = u_r + (h / 2) * r2;
    v3 = us;
    if (!stage(t + h / 2, 2 * b + 1, qs, us, urs, a3, r3)) return stop;
    dv = h * v3;
    gid::integrate(plant, q, dv, qs);
    us = u + h * a3;
    urs = u_r + h * r3;
    v4 = us;
    if (!stage(t + h, 2 * b + 2, qs, us, urs, a4, r4)) return stop;
    dv = (h / 6) * (u + 2 * v2 + 2 * v3 + v4);
    gid::integrate(plant, q, dv, q_new);
    u_new = u + (h / 6) * (a1 + 2 * a2 + 2 * a3 + a4);
    ur_new = u_r + (h / 6) * (r1 + 2 * r2 + 2 * r3 + r4);
    if (!state_ok(q_new, u_new, ur_new, threshold)) {
      q_bad = q_new, u_bad = u_new, ur_bad = ur_new;
      stop.code = LOOP_STATE;
      stop.k = k;
      stop.t_fail = times[b + 1];
      stop.rows = row;
      return stop;
    }
    q.swap(q_new);
    u.swap(u_new);
    u_r.swap(ur_new);
  }
  stop.k = k1;
  stop.rows = row;
  return stop;
}

static void plant_acceleration(const pinocchio::Model& plant, pinocchio::Data& pd, const PlantParams& pp,
                               const VectorXd& q, const VectorXd& u, const VectorXd& F, VectorXd& Ff, VectorXd& acc) {
  if (pp.friction) {  // -b u - c tanh(u / coulomb_velocity), plants.PinocchioPlant.friction
    for (Eigen::Index i = 0; i < u.size(); ++i)
      Ff[i] = F[i] + (-pp.viscous[i] * u[i] - pp.coulomb[i] * std::tanh(u[i] / pp.coulomb_velocity));
    gid::aba(plant, pd, q, u, Ff, acc);
  } else {
    gid::aba(plant, pd, q, u, F, acc);
  }
}

double friction_stiffness(const pinocchio::Model& plant, pinocchio::Data& pd, const PlantParams& pp,
                          const VectorXd& q) {
  if (!pp.friction) return 0.0;
  const int nv = plant.nv;
  Eigen::MatrixXd M(nv, nv), D = Eigen::MatrixXd::Zero(nv, nv);
  mass_matrix(plant, pd, q, M);
  for (int i = 0; i < nv; ++i) D(i, i) = pp.viscous[i] + pp.coulomb[i] / pp.coulomb_velocity;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(D, M, Eigen::EigenvaluesOnly | Eigen::Ax_lBx);
  return es.info() == Eigen::Success ? es.eigenvalues().maxCoeff() : 0.0;
}

double plant_step(const pinocchio::Model& plant, pinocchio::Data& pd, const PlantParams& pp, const VectorXd& q) {
  const double lambda = friction_stiffness(plant, pd, pp, q);
  return lambda > 0.0 ? std::min(pp.plant_dt, STABLE_STEP / lambda) : pp.plant_dt;
}

void advance(const pinocchio::Model& plant, pinocchio::Data& pd, const PlantParams& pp, VectorXd& q, VectorXd& u,
             const VectorXd& F, double h) {
  const int nv = plant.nv;
  VectorXd Ff(nv), a1(nv), a2(nv), a3(nv), a4(nv), u2(nv), u3(nv), u4(nv), qa(q.size()), qb(q.size()), dv(nv);
  const double step = plant_step(plant, pd, pp, q);
  const long m = std::max(1L, static_cast<long>(std::ceil(h / step - 1e-9)));
  const double hh = h / m;
  for (long j = 0; j < m; ++j) {
    plant_acceleration(plant, pd, pp, q, u, F, Ff, a1);
    u2 = u + hh / 2 * a1;
    dv = hh / 2 * u;
    gid::integrate(plant, q, dv, qa);
    plant_acceleration(plant, pd, pp, qa, u2, F, Ff, a2);
    u3 = u + hh / 2 * a2;
    dv = hh / 2 * u2;
    gid::integrate(plant, q, dv, qa);
    plant_acceleration(plant, pd, pp, qa, u3, F, Ff, a3);
    u4 = u + hh * a3;
    dv = hh * u3;
    gid::integrate(plant, q, dv, qa);
    plant_acceleration(plant, pd, pp, qa, u4, F, Ff, a4);
    dv = hh / 6 * (u + 2 * u2 + 2 * u3 + u4);
    gid::integrate(plant, q, dv, qb);
    q.swap(qb);
    u = u + hh / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
}

LoopStop sampled(Law& law, Observer* comp, const pinocchio::Model& plant, pinocchio::Data& pd, const PlantParams& pp,
                 const TickParams& tp, TickState& st, VectorXd& q, VectorXd& u, VectorXd& u_r, VectorXd& q_m,
                 VectorXd& u_m, const RefView& ref, const double* z, long k0, long k1, double* step_times,
                 LogView& log, long row) {
  using clock = std::chrono::steady_clock;
  LoopStop stop;
  const int nv = law.nv();
  const bool noisy = tp.noise_q.cwiseAbs().maxCoeff() > 0.0 || tp.noise_u.cwiseAbs().maxCoeff() > 0.0;
  const bool clip = tp.saturation.size() == nv;
  LawOut s;
  VectorXd qr(nv), qdr(nv), qddr(nv), F(nv), Fc(nv), dv(nv);
  for (long k = k0; k < k1; ++k) {
    const long b = k - k0;
    const double t = k * tp.dt;
    const double h = k == tp.n_ticks - 1 ? std::min(tp.dt, tp.duration - t) : tp.dt;
    if (noisy) {
      for (int i = 0; i < nv; ++i) dv[i] = tp.noise_q[i] * z[(2 * b) * nv + i];
      gid::integrate(law.model(), q, dv, q_m);
      for (int i = 0; i < nv; ++i) u_m[i] = u[i] + tp.noise_u[i] * z[(2 * b + 1) * nv + i];
    } else {
      q_m = q;
      u_m = u;
    }
    const auto c0 = clock::now();
    ref.get(b, qr, qdr, qddr);
    if (law.evaluate(q_m, u_m, u_r, qr, qdr, qddr, s) != 0) {
      stop.code = LOOP_LAW;
      stop.law_status = s.status;
      stop.k = k;
      stop.t_fail = t;
      stop.rows = row;
      return stop;
    }
    // GIDController.step's tick: finite, within the bound, |e_q| within the error bound; then u_r
    double e2 = 0.0;
    for (int i = 0; i < nv; ++i) e2 += s.e_q[i] * s.e_q[i];
    bool good = std::sqrt(e2) <= tp.error_bound;
    for (int i = 0; i < nv && good; ++i)
      good = std::isfinite(s.F[i]) && std::isfinite(s.u_r_dot[i]) && std::abs(s.F[i]) <= tp.bound[i];
    if (!good) {
      stop.code = LOOP_TICK;
      stop.k = k;
      stop.t_fail = t;
      stop.rows = row;
      return stop;
    }
    u_r += tp.dt * s.u_r_dot;
    const VectorXd* command = &s.F;
    if (comp != nullptr) {  // Compensated.step: F + the friction and the corrections, then its force bound
      int cs = comp->step(t, q_m, u_m, s.qd_r, tp.dt, s.F, Fc);
      const VectorXd& cb = comp->bound();
      for (int i = 0; i < nv && cs == 0; ++i)
        if (!(std::abs(Fc[i]) <= cb[i])) cs = 2;
      if (cs != 0) {
        st.F_fail = Fc;
        st.e_fail = s.e_q;
        stop.code = LOOP_COMP;
        stop.law_status = cs;
        stop.k = k;
        stop.t_fail = t;
        stop.rows = row;
        return stop;
      }
      command = &Fc;
    }
    step_times[k] = std::chrono::duration<double>(clock::now() - c0).count();
    st.peak = st.peak.cwiseMax(command->cwiseAbs());
    st.pending.push_back(*command);
    if (static_cast<int>(st.pending.size()) <= tp.delay) {
      F = st.pending.front();
    } else {
      F = st.pending.front();
      st.pending.pop_front();
    }
    if (clip) F = F.cwiseMax(-tp.saturation).cwiseMin(tp.saturation);
    if (k % tp.log_every == 0) log.add(row++, t, q, u, s, F);
    if (st.has_prev) st.chatter_sum += (F - st.F_prev).squaredNorm();
    st.F_prev = F;
    st.has_prev = true;
    advance(plant, pd, pp, q, u, F, h);  // PinocchioPlant.advance: RK4 steps of at most plant_dt with F held
    if (!state_ok(q, u, u_r, tp.threshold)) {
      stop.code = LOOP_STATE;
      stop.k = k + 1;
      stop.t_fail = t + h;
      stop.rows = row;
      return stop;
    }
  }
  stop.k = k1;
  stop.rows = row;
  return stop;
}

}  // namespace gid
