// Python face of the oracle bounds: the greedy oracle policy built from the true brain behind an
// M-bar (C++ task) or a StimulatedBrain (Python task), and the planning oracle (C++ tasks).
#include <pybind11/stl.h>

#include "bind.h"
#include "copac/coprocessor.h"
#include "copac/oracle_policy.h"
#include "copac/planning_oracle.h"
#include "sim/registry.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

nn::Mlp Response(const brain::Brain& brain) {
  std::unique_ptr<nn::Mlp> response = brain.ResponseNetwork();
  if (!response) {
    throw py::value_error("this brain keeps an internal state between steps (the modular RNN): its oracle "
                          "bound needs the brain's state cloned at every decision, which the oracles do not do yet");
  }
  return std::move(*response);
}

std::unique_ptr<GreedyOraclePolicy> MakeOracle(const brain::Brain& brain, const nn::Mlp& q1, const nn::Mlp& q2,
                                               double amplitude) {
  nn::Mlp response = Response(brain);
  return std::make_unique<GreedyOraclePolicy>(std::move(response), q1, q2,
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
  py::class_<PlanningOraclePolicy, StimulationPolicy>(
      m, "PlanningOraclePolicy", "the planning bound: CEM over stimulation sequences with the true brain and simulator")
      .def(py::init([](CoprocessorMdp& mdp, const std::string& model_root, int horizon, int population, int elites,
                       int iterations, uint64_t seed, double amplitude) {
             return std::make_unique<PlanningOraclePolicy>(
                 mdp, sim::MakeTask(mdp.task().spec().id, model_root), Response(mdp.brain().brain()), amplitude,
                 PlanningOracleSettings{horizon, population, elites, iterations, seed});
           }),
           py::arg("mdp"), py::arg("model_root"), py::arg("horizon") = 40, py::arg("population") = 64,
           py::arg("elites") = 8, py::arg("iterations") = 4, py::arg("seed") = 0, py::arg("amplitude") = 5.0,
           py::keep_alive<1, 2>(), "plans in a second instance of mdp's task; acts only in mdp");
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
