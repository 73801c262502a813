// gid_pin._native.Observer: the compensation of observer.hpp (the model's friction, the momentum observer and the
// learnt Coulomb friction).
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "observer.hpp"
#include "pinocchio_calls.hpp"

namespace gid_bind {

using namespace nb::literals;
using Eigen::VectorXd;
using gid::load_model;

void bind_observer(nb::module_& m) {
  nb::class_<gid::Observer>(m, "Observer")
      .def(
          "__init__",
          [](gid::Observer* self, const std::string& text, double gain, double filter, const VectorXd& viscous,
             const VectorXd& coulomb, double coulomb_velocity) {
            pinocchio::Model model = load_model(text);
            if (viscous.size() != model.nv || coulomb.size() != model.nv)
              throw std::invalid_argument("gid_pin._native.Observer: friction needs one value per joint");
            new (self) gid::Observer(model, gain, filter, viscous, coulomb, coulomb_velocity);
          },
          "model_text"_a, "gain"_a, "filter"_a, "viscous"_a, "coulomb"_a, "coulomb_velocity"_a)
      .def("set_coulomb_on_reference", &gid::Observer::set_coulomb_on_reference, "on"_a,
           "The declared Coulomb friction at qd_r (true) or at u (false, the default).")
      .def(
          "reset",
          [](gid::Observer& o, Vec q0, Vec u0) {
            if (q0.size() != o.nq() || u0.size() != o.nv())
              throw std::invalid_argument("gid_pin._native.Observer: q has size nq, u nv");
            o.reset(q0, u0);
          },
          "q0"_a, "u0"_a)
      .def(
          "step",
          [](gid::Observer& o, double t, Vec q, Vec u, Vec qd_r, double dt, Vec F, Arr out) {
            if (q.size() != o.nq() || u.size() != o.nv() || qd_r.size() != o.nv() || F.size() != o.nv() ||
                static_cast<long>(out.size()) != o.nv())
              throw std::invalid_argument("gid_pin._native.Observer: q has size nq, u, qd_r, F and out nv");
            VectorXd& F_out = o.out_buffer();
            int status = o.step(t, q, u, qd_r, dt, F, F_out);
            std::copy(F_out.data(), F_out.data() + o.nv(), out.data());
            const VectorXd& bound = o.bound();
            for (long i = 0; i < o.nv() && status == 0; ++i)
              if (!(std::abs(F_out[i]) <= bound[i])) status = 2;
            return status;
          },
          "t"_a, "q"_a, "u"_a, "qd_r"_a, "dt"_a, "F"_a, "out"_a,
          "One tick: out = F + f(u) - r_f (the friction and the observer's filtered residual), plus the learnt "
          "Coulomb feedforward on qd_r where learn_coulomb was called; 0, 1 where out is not finite, 2 where "
          "|out_i| > bound_i (set_bound).")
      .def("elapse", &gid::Observer::elapse, "h"_a,
           "The last step's interval lasted h [s] more than its dt (a late tick): the held torque is integrated "
           "over dt + h at the next step.")
      .def(
          "set_bound",
          [](gid::Observer& o, Vec bound) {
            if (bound.size() != o.nv()) throw std::invalid_argument("gid_pin._native.Observer: bound has size nv");
            o.set_bound(bound);
          },
          "bound"_a, "The force bound that step() checks (+inf: none).")
      .def(
          "learn_coulomb",
          [](gid::Observer& o, Vec limit, double window, double gap_velocity, double z) {
            if (limit.size() != o.nv()) throw std::invalid_argument("gid_pin._native.Observer: limit has size nv");
            o.learn_coulomb(limit, window, gap_velocity, z);
          },
          "limit"_a, "window"_a, "gap_velocity"_a, "z"_a,
          "Learn the Coulomb friction at the reversals of qd_r and feed it forward (coulomb.py's ReversalCoulomb).")
      .def_prop_ro("coulomb",
                   [](const gid::Observer& o) {
                     return o.coulomb() ? VectorXd(o.coulomb()->c()) : VectorXd::Zero(o.nv());
                   })
      .def_prop_ro("feedforward", [](const gid::Observer& o) { return VectorXd(o.feedforward()); })
      .def_prop_ro("r", [](const gid::Observer& o) { return VectorXd(o.r()); })
      .def_prop_ro("r_f", [](const gid::Observer& o) { return VectorXd(o.r_f()); });
}

}  // namespace gid_bind
