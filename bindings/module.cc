// The Python extension copac_cpp._core: one bind_<area>.cc per cpp/ area.
#include <pybind11/pybind11.h>

#include "bind.h"
#include "sim/mujoco_guard.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "copac C++ core: networks, tasks, SAC, brains, safety envelope, coprocessor MDPs";
  // MuJoCo's default error handler exits the process; replace it before anything loads a model
  copac::sim::InstallMujocoHandlers();
  copac::bindings::BindNn(m);
  copac::bindings::BindSim(m);
  copac::bindings::BindRl(m);
  copac::bindings::BindCopac(m);
  copac::bindings::BindAgent(m);
  copac::bindings::BindOracle(m);
  copac::bindings::BindMbpo(m);
  copac::bindings::BindCql(m);
  copac::bindings::BindRender(m);
}
