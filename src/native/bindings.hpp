// What the binding files of gid_pin._native share (module.cpp, bind_task.cpp, bind_observer.cpp).
#pragma once

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

namespace gid_bind {

namespace nb = nanobind;
using Vec = nb::DRef<const Eigen::VectorXd>;
using Arr = nb::ndarray<double, nb::c_contig, nb::device::cpu>;
using CArr = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;

// The task-space law's core (TaskCore) and the compensation's (Observer), each bound in a file of its own.
void bind_task(nb::module_& m);
void bind_observer(nb::module_& m);

}  // namespace gid_bind
