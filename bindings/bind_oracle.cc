// Python face of the oracle bounds: the greedy oracle of the true brain behind an M-bar (C++
// task) or a StimulatedBrain (Python task) — through its exact response network when the brain
// is memoryless, through clones of its state when it is recurrent — and the planning oracle.
#include <pybind11/stl.h>

#include "bind.h"
#include "copac/coprocessor.h"
#include "copac/oracle_policy.h"
#include "copac/planning_oracle.h"
#include "copac/recurrent_oracle.h"
#include "sim/registry.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

nn::Mlp Response(const brain::Brain& brain, const char* oracle) {
  std::unique_ptr<nn::Mlp> response = brain.ResponseNetwork();
  if (!response) {
    throw py::value_error(std::string(oracle) +
                          " needs a memoryless brain (the MLP brain); this one keeps an "
                          "internal state between steps");
  }
  return std::move(*response);
}

std::unique_ptr<GreedyOraclePolicy> MemorylessOracle(const brain::Brain& brain, const nn::Mlp& q1, const nn::Mlp& q2,
                                                     double amplitude) {
  return std::make_unique<GreedyOraclePolicy>(Response(brain, "the greedy oracle of a Python task"), q1, q2,
                                              MakeOracleSearch(brain.obs_dim(), brain.stim_dim(), amplitude));
}

}  // namespace

void BindOracle(py::module_& m) {
  py::class_<GreedyOraclePolicy, StimulationPolicy>(
      m, "GreedyOraclePolicy", "the oracle bound: argmax_c min(Q1, Q2)(s, f(s, c)) with the true injured brain f")
      .def_property_readonly("last_value", &GreedyOraclePolicy::last_value);
  py::class_<RecurrentOraclePolicy, StimulationPolicy>(
      m, "RecurrentOraclePolicy", "the greedy oracle of a recurrent brain: CEM on f evaluated from its cloned state")
      .def_property_readonly("last_value", &RecurrentOraclePolicy::last_value);
  m.def(
      "greedy_oracle",
      [](CoprocessorMdp& mdp, const nn::Mlp& q1, const nn::Mlp& q2, double amplitude, int population,
         int iterations) -> std::unique_ptr<StimulationPolicy> {
        const brain::Brain& brain = mdp.brain().brain();
        if (brain.ResponseNetwork()) return MemorylessOracle(brain, q1, q2, amplitude);
        RecurrentOracleSettings settings;
        settings.population = population;
        settings.iterations = iterations;
        return std::make_unique<RecurrentOraclePolicy>(mdp, q1, q2, amplitude, settings);
      },
      py::arg("mdp"), py::arg("q1"), py::arg("q2"), py::arg("amplitude") = 5.0, py::arg("population") = 128,
      py::arg("iterations") = 8, py::keep_alive<0, 1>(),
      "the greedy oracle of the brain behind a C++ M-bar: memoryless brains through their response network "
      "(grid up to d = 2, else the oracle's gradient search), recurrent ones by CEM (population, iterations) "
      "on f from the brain's cloned state");
  m.def(
      "greedy_oracle_of_brain",
      [](StimulatedBrain& brain, const nn::Mlp& q1, const nn::Mlp& q2, double amplitude) {
        return MemorylessOracle(brain.brain(), q1, q2, amplitude);
      },
      py::arg("brain"), py::arg("q1"), py::arg("q2"), py::arg("amplitude") = 5.0,
      "the greedy oracle of the (memoryless) brain behind a StimulatedBrain, for Python tasks");
  py::class_<PlanningOraclePolicy, StimulationPolicy>(
      m, "PlanningOraclePolicy", "the planning bound: CEM over stimulation sequences with the true brain and simulator")
      .def(py::init([](CoprocessorMdp& mdp, const std::string& model_root, int horizon, int population, int elites,
                       int iterations, uint64_t seed, double amplitude) {
             return std::make_unique<PlanningOraclePolicy>(
                 mdp, sim::MakeTask(mdp.task().spec().id, model_root),
                 Response(mdp.brain().brain(), "the planning oracle"), amplitude,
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
