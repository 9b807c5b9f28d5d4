// Python face of the oracle bound: the greedy oracle policy built from the true brain behind an
// M-bar (C++ task) or a StimulatedBrain (Python task).
#include <pybind11/stl.h>

#include "bind.h"
#include "copac/coprocessor.h"
#include "copac/oracle_policy.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

std::unique_ptr<GreedyOraclePolicy> MakeOracle(const brain::Brain& brain, const nn::Mlp& q1, const nn::Mlp& q2,
                                               double amplitude) {
  std::unique_ptr<nn::Mlp> response = brain.ResponseNetwork();
  if (!response) {
    throw py::value_error("this brain keeps an internal state between steps (the modular RNN): its oracle "
                          "bound needs the brain's state cloned at every decision, which the greedy oracle "
                          "does not do yet");
  }
  return std::make_unique<GreedyOraclePolicy>(std::move(*response), q1, q2,
                                              MakeOracleSearch(brain.obs_dim(), brain.stim_dim(), amplitude));
}

}  // namespace

void BindOracle(py::module_& m) {
  py::class_<GreedyOraclePolicy, StimulationPolicy>(
      m, "GreedyOraclePolicy", "the oracle bound: argmax_c min(Q1, Q2)(s, f(s, c)) with the true injured brain f")
      .def_static(
          "for_mdp",
          [](CoprocessorMdp& mdp, const nn::Mlp& q1, const nn::Mlp& q2, double amplitude) {
            return MakeOracle(mdp.brain().brain(), q1, q2, amplitude);
          },
          py::arg("mdp"), py::arg("q1"), py::arg("q2"), py::arg("amplitude") = 5.0,
          "the oracle of the brain behind a C++ M-bar (grid up to d = 2, else the oracle's gradient search)")
      .def_static(
          "for_brain",
          [](StimulatedBrain& brain, const nn::Mlp& q1, const nn::Mlp& q2, double amplitude) {
            return MakeOracle(brain.brain(), q1, q2, amplitude);
          },
          py::arg("brain"), py::arg("q1"), py::arg("q2"), py::arg("amplitude") = 5.0, "the oracle of the brain behind a StimulatedBrain (Python tasks)")
      .def_property_readonly("last_value", &GreedyOraclePolicy::last_value);
  m.def(
      "brain_response_network",
      [](CoprocessorMdp& mdp) -> py::object {
        std::unique_ptr<nn::Mlp> net = mdp.brain().brain().ResponseNetwork();
        if (!net) return py::none();
        return py::cast(std::move(*net));
      },
      py::arg("mdp"), "f(s, c) of the brain behind M-bar as one Mlp on [obs, stim] -> [-1, 1] actions, or None");
}

}  // namespace copac::bindings
