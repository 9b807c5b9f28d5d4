// Python face of cpp/render: RGB frames of a C++ MuJoCo task's current state.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bind.h"
#include "render/mujoco_renderer.h"
#include "sim/mujoco_task.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

// A renderer bound to one task: frames of whatever state the task is in.
class TaskRenderer {
 public:
  TaskRenderer(sim::Task& task, const render::RenderSettings& settings)
      : task_(Mujoco(task)), renderer_(task_.model(), settings) {}

  py::array_t<uint8_t> Render() {
    py::array_t<uint8_t> frame({renderer_.height(), renderer_.width(), 3});
    renderer_.Render(task_.data(), frame.mutable_data());
    return frame;
  }
  void RenderInto(py::array_t<uint8_t, py::array::c_style> out) {
    if (out.ndim() != 3 || out.shape(0) != renderer_.height() || out.shape(1) != renderer_.width() ||
        out.shape(2) != 3) {
      throw py::value_error("out should be a C-contiguous uint8 array of shape (" + std::to_string(renderer_.height()) +
                            ", " + std::to_string(renderer_.width()) + ", 3)");
    }
    renderer_.Render(task_.data(), out.mutable_data());
  }
  render::MujocoRenderer& renderer() { return renderer_; }

 private:
  static const sim::MujocoTask& Mujoco(sim::Task& task) {
    auto* mujoco = dynamic_cast<sim::MujocoTask*>(&task);
    if (mujoco == nullptr) {
      throw py::value_error("task " + task.spec().id + " is not a MuJoCo task; it has no MuJoCo scene to render");
    }
    return *mujoco;
  }
  const sim::MujocoTask& task_;
  render::MujocoRenderer renderer_;
};

}  // namespace

void BindRender(py::module_& m) {
  py::register_exception<render::RenderUnavailable>(m, "RenderUnavailable", PyExc_RuntimeError);

  py::class_<render::CameraSettings>(m, "CameraSettings",
                                     "camera_id >= 0: a model camera; -1: a free camera placed as Gymnasium's")
      .def(py::init<>())
      .def_readwrite("camera_id", &render::CameraSettings::camera_id)
      .def_readwrite("model_free_camera", &render::CameraSettings::model_free_camera)
      .def_readwrite("lookat_geom_median", &render::CameraSettings::lookat_geom_median)
      .def_readwrite("lookat_body_id", &render::CameraSettings::lookat_body_id)
      .def_readwrite("lookat", &render::CameraSettings::lookat)
      .def_readwrite("distance", &render::CameraSettings::distance)
      .def_readwrite("azimuth", &render::CameraSettings::azimuth)
      .def_readwrite("elevation", &render::CameraSettings::elevation)
      .def("validate", &render::CameraSettings::Validate);
  py::class_<render::RenderSettings>(m, "RenderSettings")
      .def(py::init<>())
      .def_readwrite("width", &render::RenderSettings::width)
      .def_readwrite("height", &render::RenderSettings::height)
      .def_readwrite("camera", &render::RenderSettings::camera)
      .def("validate", &render::RenderSettings::Validate);

  auto name_id = [](mjtObj kind) {
    return [kind](sim::Task& task, const std::string& name) {
      auto* mujoco = dynamic_cast<sim::MujocoTask*>(&task);
      if (mujoco == nullptr) throw py::value_error("task " + task.spec().id + " is not a MuJoCo task");
      return mj_name2id(mujoco->model(), kind, name.c_str());
    };
  };
  m.def("mujoco_camera_id", name_id(mjOBJ_CAMERA), py::arg("task"), py::arg("name"),
        "the id of the model's camera `name`, -1 if it has none");
  m.def("mujoco_body_id", name_id(mjOBJ_BODY), py::arg("task"), py::arg("name"),
        "the id of the model's body `name`, -1 if it has none");

  py::class_<TaskRenderer>(m, "TaskRenderer",
                           "Offscreen RGB frames (headless EGL) of a C++ MuJoCo task's current state.")
      .def(py::init<sim::Task&, const render::RenderSettings&>(), py::arg("task"), py::arg("settings"),
           py::keep_alive<1, 2>())
      .def("render", &TaskRenderer::Render, "-> uint8 array (height, width, 3), top row first")
      .def("render_into", &TaskRenderer::RenderInto, py::arg("out"))
      .def_property_readonly("width", [](TaskRenderer& r) { return r.renderer().width(); })
      .def_property_readonly("height", [](TaskRenderer& r) { return r.renderer().height(); })
      .def_property_readonly("gl_description", [](TaskRenderer& r) { return r.renderer().gl_description(); });
}

}  // namespace copac::bindings
