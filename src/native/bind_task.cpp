// gid_pin._native.TaskCore: the task-space law of task_law.hpp, with its path sampled in C++ where it can be.
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "pinocchio_calls.hpp"
#include "task_law.hpp"

namespace gid_bind {

using namespace nb::literals;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using gid::load_model;

namespace {

struct TaskCore {
  gid::TaskLaw law;
  gid::TaskOut out;
  gid::TaskRef ref;
  Eigen::Vector3d x_r, xd_r, xdd_r;
  TaskCore(const std::string& text, long frame, const VectorXd& params, const MatrixXd& W, const VectorXd& nominal,
           double posture_weight, const VectorXd& lower, const VectorXd& upper, const VectorXd& limits,
           double damping_weight)
      : law(load_model(text), static_cast<pinocchio::FrameIndex>(frame < 0 ? 0 : frame), task_params(params, W),
            task_objectives(nominal, posture_weight, lower, upper, limits, damping_weight)) {
    // every size the law reads, against the model's, whatever the caller: no read past a buffer
    const long nv = law.nv();
    if (frame < 0 || frame >= law.nframes())
      throw std::invalid_argument("gid_pin._native.TaskCore: the frame is not one of the model's");
    if (nominal.size() != 0 && (nominal.size() != nv || !nominal.allFinite()))
      throw std::invalid_argument("gid_pin._native.TaskCore: the nominal posture needs nv finite values");
    if (lower.size() != nv || upper.size() != nv || lower.hasNaN() || upper.hasNaN())
      throw std::invalid_argument("gid_pin._native.TaskCore: the joint bounds need nv values each, no NaN");
    if (limits.size() != 0 && limits.size() != 3)
      throw std::invalid_argument("gid_pin._native.TaskCore: the joint-limit objective needs 3 values");
  }

  static gid::TaskParams task_params(const VectorXd& v, const MatrixXd& W) {
    if (v.size() != 8 || W.rows() != 3 || W.cols() != 3)
      throw std::invalid_argument("gid_pin._native: expected the 8 task parameters and W 3 x 3");
    gid::TaskParams p;
    p.a1 = v[0];
    p.a2 = v[1];
    p.p = v[2];
    p.scaling = static_cast<int>(v[3]);
    p.rho_0 = v[4];
    p.task_damping = v[5];
    p.guard = static_cast<int>(v[6]);
    p.jacobian_damping = v[7];
    p.W = W;
    return p;
  }

  // nominal empty: no posture; limits = (weight, activation, floor), empty: no barrier
  static gid::TaskObjectives task_objectives(const VectorXd& nominal, double posture_weight, const VectorXd& lower,
                                             const VectorXd& upper, const VectorXd& limits, double damping_weight) {
    gid::TaskObjectives o;
    o.posture = nominal.size() > 0;
    o.nominal = nominal;
    o.posture_weight = posture_weight;
    o.limits = limits.size() == 3;
    o.lower = lower;
    o.upper = upper;
    if (o.limits) {
      o.limits_weight = limits[0];
      o.activation = limits[1];
      o.floor = limits[2];
    }
    o.damping_weight = damping_weight;
    return o;
  }
};

}  // namespace

void bind_task(nb::module_& m) {
  nb::class_<TaskCore>(m, "TaskCore")
      .def(nb::init<const std::string&, long, const VectorXd&, const MatrixXd&, const VectorXd&, double,
                    const VectorXd&, const VectorXd&, const VectorXd&, double>(),
           "model_text"_a, "frame"_a, "params"_a, "W"_a, "nominal"_a, "posture_weight"_a, "lower"_a, "upper"_a,
           "limits"_a, "damping_weight"_a)
      .def(
          "set_reference",
          [](TaskCore& c, int kind, Vec center, Vec e1, Vec e2, double radius, double omega, double phase) {
            if (center.size() != 3 || e1.size() != 3 || e2.size() != 3)
              throw std::invalid_argument("gid_pin._native: the path's centre and axes have 3 values");
            c.ref.kind = kind;
            c.ref.center = center;
            c.ref.e1 = e1;
            c.ref.e2 = e2;
            c.ref.radius = radius;
            c.ref.omega = omega;
            c.ref.phase = phase;
          },
          "kind"_a, "center"_a, "e1"_a, "e2"_a, "radius"_a, "omega"_a, "phase"_a,
          "Sample the path in C++ (1: a circle, 2: a hold at center; 0: the caller passes each sample).")
      .def_prop_ro("has_reference", [](const TaskCore& c) { return c.ref.kind != 0; })
      .def(
          "step",
          [](TaskCore& c, double t, Vec q, Vec u, Vec sample, Vec bound, double error_bound, Arr out) {
            const long n = c.law.nv();
            if (q.size() != c.law.nq() || u.size() != n || bound.size() != n ||
                (sample.size() != 9 && !(sample.size() == 0 && c.ref.kind != 0)))
              throw std::invalid_argument("gid_pin._native: q has size nq, u and bound nv, the sample 9 (or 0 with "
                                          "a path set)");
            if (static_cast<long>(out.size()) != 7 * n + 15)
              throw std::invalid_argument("gid_pin._native: out must have 7 nv + 15 values");
            if (!(q.allFinite() && u.allFinite())) return nb::make_tuple(3, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            if (sample.size() == 9) {
              c.x_r = sample.segment<3>(0);
              c.xd_r = sample.segment<3>(3);
              c.xdd_r = sample.segment<3>(6);
            } else {
              gid::sample_task_reference(c.ref, t, c.x_r, c.xd_r, c.xdd_r);
            }
            gid::TaskOut& o = c.out;
            c.law.evaluate(q, u, c.x_r, c.xd_r, c.xdd_r, o);
            if (o.status != 0) return nb::make_tuple(o.status, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            double* p = out.data();
            const VectorXd* rows[7] = {&o.tau, &o.F, &o.A, &o.A_s, &o.y, &o.qd_r, &o.x_coords};
            for (int r = 0; r < 7; ++r) std::copy(rows[r]->data(), rows[r]->data() + n, p + r * n);
            const Eigen::Vector3d* tail[5] = {&o.x, &o.e_x, &o.e_xd, &c.x_r, &c.xd_r};
            for (int r = 0; r < 5; ++r) std::copy(tail[r]->data(), tail[r]->data() + 3, p + 7 * n + 3 * r);
            int code = 0;  // 1 F not finite, 2 |F| past the bound, 3 |e_x| past the error bound
            for (long i = 0; i < n && code == 0; ++i) {
              if (!std::isfinite(o.F[i])) code = 1;
            }
            for (long i = 0; i < n && code == 0; ++i) {
              if (!(std::abs(o.F[i]) <= bound[i])) code = 2;
            }
            if (code == 0 && !(o.e_x.norm() <= error_bound)) code = 3;
            return nb::make_tuple(0, code, o.B, o.phi, o.phi_dot, o.posture_value, o.limits_value, o.damping_value);
          },
          "t"_a, "q"_a, "u"_a, "sample"_a, "bound"_a, "error_bound"_a, "out"_a,
          "The task-space law at time t and (q, u), the path's sample (x_r, xd_r, xdd_r) given (9 values) or "
          "sampled in C++ (none given, set_reference), and step()'s checks: rows tau, F, A, A_s, y, qd_r, x (joint "
          "coordinates) of nv, then the frame's x, e_x, e_x_dot, and x_r, xd_r, into out; returns (status: 0 ok, "
          "2 M not positive definite, 3 q or u not finite; code: 0, 1 F not finite, 2 |F| past bound, 3 |e_x| past "
          "error_bound; B, phi, phi_dot, the posture's, the limits' and the damping's measures).");
}

}  // namespace gid_bind
