// gid_pin._native: the compiled core (see gid_pin/control/native.py for how Python uses it).
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include "law.hpp"
#include "loops.hpp"
#include "observer.hpp"
#include "pinocchio_calls.hpp"
#include "reference.hpp"
#include "bindings.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using gid_bind::Arr;
using gid_bind::CArr;
using gid_bind::Vec;

namespace {

using gid::load_model;

gid::LawParams law_params(const VectorXd& v) {
  if (v.size() != 17) throw std::invalid_argument("gid_pin._native: expected the 17 kernel parameters");
  gid::LawParams p;
  p.a1 = v[0];
  p.a2 = v[1];
  p.p = v[2];
  p.scaling = static_cast<int>(v[3]);
  p.beta = v[4];
  p.h = v[5];
  p.projected = v[6] != 0.0;
  p.desired = v[7] != 0.0;
  p.ref_ccgi = v[8] != 0.0;
  p.a_zero = v[9];
  p.sing_tol = v[10];
  p.guard = static_cast<int>(v[11]);
  p.rho_0 = v[12];
  p.kappa = v[13];
  p.epsilon = v[14];
  p.kp = v[15];
  p.kd = v[16];
  return p;
}

// The robot a plant integrates: its model, and the joint friction of plants.PinocchioPlant.
struct Plant {
  pinocchio::Model model;
  pinocchio::Data data;
  gid::PlantParams params;
  Plant(const std::string& text, const VectorXd& viscous, const VectorXd& coulomb, double coulomb_velocity,
        double plant_dt)
      : model(load_model(text)), data(model) {
    params.viscous = viscous;
    params.coulomb = coulomb;
    params.coulomb_velocity = coulomb_velocity;
    params.plant_dt = plant_dt;
    params.friction = viscous.cwiseAbs().maxCoeff() > 0.0 || coulomb.cwiseAbs().maxCoeff() > 0.0;
    if (viscous.size() != model.nv || coulomb.size() != model.nv)
      throw std::invalid_argument("gid_pin._native: friction needs one value per joint");
  }
};

struct Core {
  gid::Law law;
  gid::LawOut out;
  gid::RefSpec ref;
  VectorXd rq, rqd, rqdd;
  Core(const std::string& text, bool flat, const VectorXd& params, const MatrixXd& Q)
      : law(load_model(text), flat, law_params(params), Q) {}
};

// The law at a state, written into out (rows tau, F, u_r_dot, A, A_s, e_u, e_q[, q_r, qd_r, qdd_r]) and X.
void write_out(const gid::LawOut& o, long n, Arr& out, Arr& X) {
  double* p = out.data();
  const VectorXd* rows[7] = {&o.tau, &o.F, &o.u_r_dot, &o.A, &o.A_s, &o.e_u, &o.e_q};
  for (int r = 0; r < 7; ++r) std::copy(rows[r]->data(), rows[r]->data() + n, p + r * n);
  Eigen::Map<Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(X.data(), n, n) = o.X;
}

// fastlaw.tick: 1 not finite, 2 F out of bound, 3 |e_q| out of bound; 0 with u_r + dt u_r_dot written
int tick(const gid::LawOut& o, long n, const VectorXd& u_r, double dt, const VectorXd& bound, double error_bound,
         double* u_r_next) {
  double e2 = 0.0;
  for (long i = 0; i < n; ++i) {
    if (!(std::isfinite(o.F[i]) && std::isfinite(o.u_r_dot[i]))) return 1;
    if (!(std::abs(o.F[i]) <= bound[i])) return 2;
    e2 += o.e_q[i] * o.e_q[i];
  }
  if (!(std::sqrt(e2) <= error_bound)) return 3;
  for (long i = 0; i < n; ++i) u_r_next[i] = u_r[i] + dt * o.u_r_dot[i];
  return 0;
}

void check_state(const Core& c, const VectorXd& q, const VectorXd& u) {
  if (q.size() != c.law.model().nq || u.size() != c.law.model().nv)
    throw std::invalid_argument("gid_pin._native: q has size nq, u, u_r and the reference nv");
}

gid::LogView log_view(nb::tuple logs, int nq, int nv, long rows_needed) {
  if (nb::len(logs) != 11) throw std::invalid_argument("gid_pin._native: expected 11 log arrays");
  double* p[11];
  const long widths[11] = {1, nq, nv, nv, nv, nv, nv, nv, 1, 1, 1};
  for (int i = 0; i < 11; ++i) {
    Arr a = nb::cast<Arr>(logs[i]);
    if (static_cast<long>(a.size()) < rows_needed * widths[i])
      throw std::invalid_argument("gid_pin._native: a log array is too small");
    p[i] = a.data();
  }
  return gid::LogView{p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], nq, nv};
}

struct Sampler {
  Core& core;
  Plant& plant;
  gid::Observer* comp = nullptr;  // Compensated's compiled core (set_compensation), or none
  gid::TickParams tp;
  gid::TickState st;
  Sampler(Core& c, Plant& p, double dt, double duration, double threshold, double error_bound, long n_ticks,
          long log_every, int delay, const VectorXd& bound, const VectorXd& saturation, const VectorXd& noise_q,
          const VectorXd& noise_u)
      : core(c), plant(p) {
    tp.dt = dt;
    tp.duration = duration;
    tp.threshold = threshold;
    tp.error_bound = error_bound;
    tp.n_ticks = n_ticks;
    tp.log_every = log_every;
    tp.delay = delay;
    tp.bound = bound;
    tp.saturation = saturation;
    tp.noise_q = noise_q;
    tp.noise_u = noise_u;
    st.peak = VectorXd::Zero(c.law.nv());
  }
};

}  // namespace

NB_MODULE(_native, m) {
  m.doc() = "gid_pin's compiled core: the law (111) and its closed loops against Pinocchio's C++ API";
  m.attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;

  nb::class_<Core>(m, "Core")
      .def(nb::init<const std::string&, bool, const VectorXd&, const MatrixXd&>(), "model_text"_a, "flat"_a,
           "params"_a, "Q"_a)
      .def_prop_ro("nv", [](const Core& c) { return c.law.nv(); })
      .def(
          "law",
          [](Core& c, Vec q, Vec u, Vec u_r, Vec q_r, Vec qd_r, Vec qdd_r, Arr out, Arr X) {
            check_state(c, q, u);
            const long n = c.law.nv();
            if (static_cast<long>(out.size()) != 7 * n || static_cast<long>(X.size()) != n * n)
              throw std::invalid_argument("gid_pin._native: out must be 7 x nv and X nv x nv");
            gid::LawOut& o = c.out;
            c.law.evaluate(q, u, u_r, q_r, qd_r, qdd_r, o);
            if (o.status >= 2) return nb::make_tuple(0.0, false, o.status, 0.0, 0.0);
            write_out(o, n, out, X);
            return nb::make_tuple(o.B, o.damped, o.status, o.phi, o.phi_dot);
          },
          "q"_a, "u"_a, "u_r"_a, "q_r"_a, "qd_r"_a, "qdd_r"_a, "out"_a, "X"_a,
          "The law at (q, u, u_r) against the reference sample.  Writes tau, F, u_r_dot, A, A_s, e_u, e_q into the "
          "rows of out (7 x nv, C order) and the gain into X; returns (B, damped, status, phi, phi_dot).")
      .def(
          "step",
          [](Core& c, Vec q, Vec u, Vec u_r, Vec q_r, Vec qd_r, Vec qdd_r, double dt, Vec bound, double error_bound,
             Arr out, Arr X, Arr u_r_next) {
            check_state(c, q, u);
            const long n = c.law.nv();
            if (static_cast<long>(out.size()) != 7 * n || static_cast<long>(X.size()) != n * n ||
                static_cast<long>(u_r_next.size()) != n || bound.size() != n)
              throw std::invalid_argument("gid_pin._native: out must be 7 x nv, X nv x nv, u_r_next and bound nv");
            gid::LawOut& o = c.out;
            c.law.evaluate(q, u, u_r, q_r, qd_r, qdd_r, o);
            if (o.status >= 2) return nb::make_tuple(0.0, false, o.status, 0.0, 0.0, 0);
            write_out(o, n, out, X);
            const int code = tick(o, n, u_r, dt, bound, error_bound, u_r_next.data());
            return nb::make_tuple(o.B, o.damped, o.status, o.phi, o.phi_dot, code);
          },
          "q"_a, "u"_a, "u_r"_a, "q_r"_a, "qd_r"_a, "qdd_r"_a, "dt"_a, "bound"_a, "error_bound"_a, "out"_a, "X"_a,
          "u_r_next"_a,
          "law() and the checks of one step() (fastlaw.tick) in one call: (B, damped, status, phi, phi_dot, code).")
      .def(
          "set_reference",
          [](Core& c, int kind, const MatrixXd& table, double l) {
            if (kind == 1 && (table.rows() != 6 || table.cols() != c.law.nv()))
              throw std::invalid_argument("gid_pin._native: a Sinusoid table is 6 x nv");
            if (kind == 2 && c.law.nv() != 2) throw std::invalid_argument("gid_pin._native: the RP reference is 2-D");
            c.ref.kind = kind;
            c.ref.table = table;
            c.ref.l = l;
          },
          "kind"_a, "table"_a, "l"_a,
          "Sample the reference in C++ (1: Sinusoid with its table, 2: the paper's RP reference with l; 0: not).")
      .def_prop_ro("has_reference", [](const Core& c) { return c.ref.kind != 0; })
      .def(
          "step_at",
          [](Core& c, double t, Vec q, Vec u, Vec u_r, double dt, Vec bound, double error_bound, Arr out, Arr X,
             Arr u_r_next) {
            check_state(c, q, u);
            const long n = c.law.nv();
            if (c.ref.kind == 0) throw std::invalid_argument("gid_pin._native: no reference set (set_reference)");
            if (static_cast<long>(out.size()) != 10 * n || static_cast<long>(X.size()) != n * n ||
                static_cast<long>(u_r_next.size()) != n || bound.size() != n)
              throw std::invalid_argument("gid_pin._native: out must be 10 x nv, X nv x nv, u_r_next and bound nv");
            gid::sample_reference(c.ref, t, c.rq, c.rqd, c.rqdd);
            double* p = out.data();
            std::copy(c.rq.data(), c.rq.data() + n, p + 7 * n);
            std::copy(c.rqd.data(), c.rqd.data() + n, p + 8 * n);
            std::copy(c.rqdd.data(), c.rqdd.data() + n, p + 9 * n);
            gid::LawOut& o = c.out;
            c.law.evaluate(q, u, u_r, c.rq, c.rqd, c.rqdd, o);
            if (o.status >= 2) return nb::make_tuple(0.0, false, o.status, 0.0, 0.0, 0);
            write_out(o, n, out, X);
            const int code = dt > 0.0 ? tick(o, n, u_r, dt, bound, error_bound, u_r_next.data()) : 0;
            return nb::make_tuple(o.B, o.damped, o.status, o.phi, o.phi_dot, code);
          },
          "t"_a, "q"_a, "u"_a, "u_r"_a, "dt"_a, "bound"_a, "error_bound"_a, "out"_a, "X"_a, "u_r_next"_a,
          "The law at time t with the reference sampled in C++ (rows 7..9 of out: q_r, qd_r, qdd_r); with dt > 0 "
          "also the checks of one step() and u_r_next (code as in step); with dt = 0 the law alone (code 0).")
      .def(
          "time_calls",
          [](Core& c, Vec q, Vec u, Vec u_r, long reps) {
            check_state(c, q, u);
            const VectorXd qq = q, uu = u, rr = u_r;
            const auto t0 = std::chrono::steady_clock::now();
            for (long i = 0; i < reps; ++i) c.law.pinocchio_calls(qq, uu, rr);
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
          },
          "q"_a, "u"_a, "u_r"_a, "reps"_a,
          "Seconds per call of the law's two Pinocchio calls (nonLinearEffects, computeRNEADerivatives), in C++.")
      .def(
          "time_law",
          [](Core& c, Vec q, Vec u, Vec u_r, Vec q_r, Vec qd_r, Vec qdd_r, long reps) {
            check_state(c, q, u);
            const VectorXd qq = q, uu = u, rr = u_r, a = q_r, b = qd_r, d = qdd_r;
            const auto t0 = std::chrono::steady_clock::now();
            for (long i = 0; i < reps; ++i) c.law.evaluate(qq, uu, rr, a, b, d, c.out);
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
          },
          "q"_a, "u"_a, "u_r"_a, "q_r"_a, "qd_r"_a, "qdd_r"_a, "reps"_a, "Seconds per evaluation of the law, in C++.")
      .def(
          "time_aba",
          [](Core& c, Vec q, Vec u, Vec F, long reps) {
            check_state(c, q, u);
            const VectorXd qq = q, uu = u, ff = F;
            VectorXd acc(c.law.nv());
            const auto t0 = std::chrono::steady_clock::now();
            for (long i = 0; i < reps; ++i) gid::aba(c.law.model(), c.law.data(), qq, uu, ff, acc);
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
          },
          "q"_a, "u"_a, "F"_a, "reps"_a, "Seconds per ABA call, in C++.");

  gid_bind::bind_task(m);
  gid_bind::bind_observer(m);

  nb::class_<Plant>(m, "Plant")
      .def(nb::init<const std::string&, const VectorXd&, const VectorXd&, double, double>(), "model_text"_a,
           "viscous"_a, "coulomb"_a, "coulomb_velocity"_a, "plant_dt"_a)
      .def(
          "advance",
          [](Plant& p, Vec q0, Vec u0, Vec F, double h) {
            if (q0.size() != p.model.nq || u0.size() != p.model.nv || F.size() != p.model.nv)
              throw std::invalid_argument("gid_pin._native.Plant.advance: q has size nq, u and F nv");
            if (!(h > 0.0) || !std::isfinite(h))
              throw std::invalid_argument("gid_pin._native.Plant.advance: expected a duration > 0 [s]");
            VectorXd q = q0, u = u0;
            const VectorXd f = F;
            gid::advance(p.model, p.data, p.params, q, u, f, h);
            return nb::make_tuple(q, u);
          },
          "q"_a, "u"_a, "F"_a, "h"_a,
          "(q, u) after h [s] with F held: RK4 steps of at most plant_dt (shorter where the joint friction is "
          "stiff at q: step) on ABA with the joint friction (plants.PinocchioPlant.advance).")
      .def(
          "step",
          [](Plant& p, Vec q) {
            if (q.size() != p.model.nq) throw std::invalid_argument("gid_pin._native.Plant.step: q has size nq");
            const VectorXd qq = q;
            return gid::plant_step(p.model, p.data, p.params, qq);
          },
          "q"_a, "The RK4 step at q [s]: plant_dt, or 2 / (the friction's stiffness) where that is shorter.");

  m.def(
      "rk4",
      [](Core& c, Plant& plant, Vec q0, Vec u0, Vec ur0, CArr times, CArr ref, long k0, long k1, long log_every,
         double threshold, nb::tuple logs, long row) {
        check_state(c, q0, u0);
        const long steps = k1 - k0;
        const int nv = c.law.nv();
        if (static_cast<long>(times.size()) < steps + 1 || static_cast<long>(ref.size()) < (2 * steps + 1) * 3 * nv)
          throw std::invalid_argument("gid_pin._native.rk4: times or reference samples too short");
        if (log_every < 1 || k0 < 0 || k1 < k0) throw std::invalid_argument("gid_pin._native.rk4: bad step range");
        const long rows_needed = row + (k1 + log_every - 1) / log_every - (k0 + log_every - 1) / log_every;
        gid::LogView log = log_view(logs, c.law.model().nq, nv, rows_needed);
        VectorXd q = q0, u = u0, ur = ur0, qb, ub, urb;
        gid::RefView rv{ref.data(), nv};
        gid::LoopStop s;
        {
          nb::gil_scoped_release release;
          s = gid::rk4(c.law, plant.model, plant.data, q, u, ur, times.data(), rv, k0, k1, log_every, threshold, log,
                       row, qb, ub, urb);
        }
        return nb::make_tuple(s.code, s.k, s.law_status, s.rows, s.t_fail, q, u, ur, qb, ub, urb);
      },
      "core"_a, "plant"_a, "q"_a, "u"_a, "u_r"_a, "times"_a, "ref"_a, "k0"_a, "k1"_a, "log_every"_a, "threshold"_a,
      "logs"_a, "row"_a,
      "RK4 steps k0..k1 of the continuous loop: (code, k, law_status, rows, t_fail, q, u, u_r, and the q, u, u_r "
      "that failed the state check).");

  nb::class_<Sampler>(m, "Sampler")
      .def(nb::init<Core&, Plant&, double, double, double, double, long, long, int, const VectorXd&,
                    const VectorXd&, const VectorXd&, const VectorXd&>(),
           nb::keep_alive<1, 2>(), nb::keep_alive<1, 3>())
      .def(
          "set_compensation",
          [](Sampler& s, gid::Observer& o) {
            if (o.nv() != s.core.law.nv() || o.nq() != s.core.law.model().nq)
              throw std::invalid_argument("gid_pin._native.Sampler: the compensation has another model's size");
            s.comp = &o;
          },
          "observer"_a, nb::keep_alive<1, 2>(),
          "Add the compensation's force to the law's each tick (Compensated.step), its bound checked.")
      .def_prop_ro("failed_command", [](const Sampler& s) { return VectorXd(s.st.F_fail); })
      .def_prop_ro("failed_error", [](const Sampler& s) { return VectorXd(s.st.e_fail); })
      .def_prop_ro("peak", [](const Sampler& s) { return VectorXd(s.st.peak); })
      .def_prop_ro("chatter_sum", [](const Sampler& s) { return s.st.chatter_sum; })
      .def_prop_ro("last_applied",
                   [](const Sampler& s) { return s.st.has_prev ? VectorXd(s.st.F_prev) : VectorXd(); })
      .def(
          "run",
          [](Sampler& sm, Vec q0, Vec u0, Vec ur0, CArr ref, CArr z, long k0, long k1, Arr step_times, nb::tuple logs,
             long row) {
            Core& c = sm.core;
            check_state(c, q0, u0);
            const int nv = c.law.nv();
            const long ticks = k1 - k0;
            if (static_cast<long>(ref.size()) < ticks * 3 * nv || static_cast<long>(step_times.size()) < k1)
              throw std::invalid_argument("gid_pin._native.Sampler.run: reference samples or step_times too short");
            const bool noisy = sm.tp.noise_q.cwiseAbs().maxCoeff() > 0.0 || sm.tp.noise_u.cwiseAbs().maxCoeff() > 0.0;
            if (noisy && static_cast<long>(z.size()) < ticks * 2 * nv)
              throw std::invalid_argument("gid_pin._native.Sampler.run: noise samples too short");
            const long le = sm.tp.log_every;
            if (le < 1 || k0 < 0 || k1 < k0) throw std::invalid_argument("gid_pin._native.Sampler.run: bad tick range");
            const long rows_needed = row + (k1 + le - 1) / le - (k0 + le - 1) / le;
            gid::LogView log = log_view(logs, c.law.model().nq, nv, rows_needed);
            VectorXd q = q0, u = u0, ur = ur0, q_m = q0, u_m = u0;
            gid::RefView rv{ref.data(), nv};
            gid::LoopStop s;
            {
              nb::gil_scoped_release release;
              s = gid::sampled(c.law, sm.comp, sm.plant.model, sm.plant.data, sm.plant.params, sm.tp, sm.st, q, u, ur,
                               q_m, u_m, rv, z.data(), k0, k1, step_times.data(), log, row);
            }
            return nb::make_tuple(s.code, s.k, s.law_status, s.rows, s.t_fail, q, u, ur, q_m, u_m);
          },
          "q"_a, "u"_a, "u_r"_a, "ref"_a, "z"_a, "k0"_a, "k1"_a, "step_times"_a, "logs"_a, "row"_a,
          "Ticks k0..k1: (code, k, law_status, rows, t_fail, q, u, u_r, q_m, u_m).");
}
