// Declarations shared by the binding files.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include <Eigen/Core>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace copac::bindings {

using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

// A 1-D float64 array as an Eigen vector (no copy); ValueError naming `what` otherwise.
inline Eigen::Map<const Eigen::VectorXd> Vector1d(const DoubleArray& a, const char* what) {
  if (a.ndim() != 1) throw pybind11::value_error(std::string(what) + " should be a 1-D array");
  return {a.data(), a.shape(0)};
}

// A float32 setting as the decimal it was written as (5e-3, not 0.004999999888), for config files.
inline double Decimal(float value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.7g", value);
  return std::strtod(text, nullptr);
}

void BindNn(pybind11::module_& m);
void BindSim(pybind11::module_& m);
void BindRl(pybind11::module_& m);
void BindCopac(pybind11::module_& m);
void BindAgent(pybind11::module_& m);
void BindOracle(pybind11::module_& m);
void BindMbpo(pybind11::module_& m);
void BindCql(pybind11::module_& m);
void BindRender(pybind11::module_& m);

}  // namespace copac::bindings
