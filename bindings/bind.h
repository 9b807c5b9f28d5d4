// Declarations shared by the binding files.
#pragma once

#include <pybind11/pybind11.h>

namespace copac::bindings {

void BindNn(pybind11::module_& m);
void BindSim(pybind11::module_& m);
void BindRl(pybind11::module_& m);
void BindCopac(pybind11::module_& m);

}  // namespace copac::bindings
