// Python face of cpp/nn: Mlp and Adam over numpy float32 arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bind.h"
#include "nn/adam.h"
#include "nn/mlp.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

using nn::Matrix;
using nn::Vector;

// Copies a 2-D numpy array into a row-major batch, checking shape and finiteness.
Matrix ToBatch(const FloatArray& array, int cols, const char* what) {
  if (array.ndim() != 2 || array.shape(1) != cols) {
    std::string shape;
    for (py::ssize_t i = 0; i < array.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(array.shape(i));
    throw py::value_error(std::string(what) + " should have shape (batch, " + std::to_string(cols) + "), got (" +
                          shape + ")");
  }
  Matrix batch = Eigen::Map<const Matrix>(array.data(), array.shape(0), cols);
  if (!batch.allFinite()) throw py::value_error(std::string(what) + " contains NaN or inf");
  return batch;
}

}  // namespace

void BindNn(py::module_& m) {
  py::class_<nn::Mlp>(m, "Mlp", "Float32 fully connected network with batched forward/backward.")
      .def(py::init([](std::vector<int> sizes, const std::string& hidden, const std::string& output, uint64_t seed) {
             nn::MlpSettings settings{std::move(sizes), nn::ParseActivation(hidden), nn::ParseActivation(output)};
             nn::Mlp mlp(settings);
             std::mt19937_64 rng(seed);
             mlp.InitUniform(rng);
             return mlp;
           }),
           py::arg("sizes"), py::arg("hidden") = "relu", py::arg("output") = "identity", py::arg("seed") = 0,
           "sizes: widths from input to output; hidden/output: identity, relu, tanh or silu. "
           "Weights start as PyTorch's nn.Linear default, drawn from `seed`.")
      .def(
          "forward",
          [](nn::Mlp& self, const FloatArray& x) -> Matrix { return self.Forward(ToBatch(x, self.input_size(), "x")); },
          py::arg("x"), "x: (batch, input_size) -> (batch, output_size)")
      .def(
          "backward",
          [](nn::Mlp& self, const FloatArray& grad) -> Matrix {
            return self.Backward(ToBatch(grad, self.output_size(), "grad_output"));
          },
          py::arg("grad_output"), "dL/dy of the last forward batch -> dL/dx; stores parameter gradients in .gradients")
      .def(
          "input_gradient",
          [](nn::Mlp& self, const FloatArray& grad) -> Matrix {
            return self.InputGradient(ToBatch(grad, self.output_size(), "grad_output"));
          },
          py::arg("grad_output"), "dL/dy -> dL/dx without touching the parameter gradients")
      .def_property(
          "parameters", [](const nn::Mlp& self) -> Vector { return self.parameters(); },
          [](nn::Mlp& self, const FloatArray& values) {
            if (values.ndim() != 1) throw py::value_error("parameters should be a 1-D array");
            Vector v = Eigen::Map<const Vector>(values.data(), values.shape(0));
            if (!v.allFinite()) throw py::value_error("parameters contain NaN or inf");
            self.SetParameters(v);
          },
          "all weights and biases, flat (per layer: W row-major (out x in), then b)")
      .def_property_readonly("gradients", [](const nn::Mlp& self) -> Vector { return self.gradients(); })
      .def_property_readonly("sizes", [](const nn::Mlp& self) { return self.settings().sizes; })
      .def_property_readonly("input_size", &nn::Mlp::input_size)
      .def_property_readonly("output_size", &nn::Mlp::output_size)
      .def("weight",
           [](const nn::Mlp& self, int layer) -> Matrix {
             if (layer < 0 || layer >= self.num_layers()) throw py::index_error("layer out of range");
             return self.weight(layer);
           })
      .def("bias",
           [](const nn::Mlp& self, int layer) -> Vector {
             if (layer < 0 || layer >= self.num_layers()) throw py::index_error("layer out of range");
             return self.bias(layer);
           })
      .def("save", &nn::Mlp::Save, py::arg("path"), "checksummed file, written atomically")
      .def_static("load", &nn::Mlp::Load, py::arg("path"))
      // pickle, copy and deepcopy: the architecture and every parameter bit for bit (what save
      // writes); the gradients and forward caches start empty in the copy
      .def(SerializedPickle<nn::Mlp>("Mlp"));

  py::class_<nn::Adam>(m, "Adam", "Adam with torch.optim.Adam semantics over one Mlp.")
      .def(py::init([](const nn::Mlp& mlp, float lr, float beta1, float beta2, float eps, float weight_decay) {
             return nn::Adam(nn::AdamSettings{lr, beta1, beta2, eps, weight_decay}, mlp.parameters().size());
           }),
           py::arg("mlp"), py::arg("lr") = 3e-4f, py::arg("beta1") = 0.9f, py::arg("beta2") = 0.999f,
           py::arg("eps") = 1e-8f, py::arg("weight_decay") = 0.0f)
      .def(
          "step", [](nn::Adam& self, nn::Mlp& mlp) { self.Step(mlp.parameters(), mlp.gradients()); }, py::arg("mlp"),
          "one update of mlp.parameters from mlp.gradients")
      .def("reset", &nn::Adam::Reset)
      .def_property_readonly("step_count", &nn::Adam::step_count)
      .def_property_readonly("first_moment", [](const nn::Adam& self) -> Vector { return self.first_moment(); })
      .def_property_readonly("second_moment", [](const nn::Adam& self) -> Vector { return self.second_moment(); });
}

}  // namespace copac::bindings
