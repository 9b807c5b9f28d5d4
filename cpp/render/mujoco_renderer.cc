#include "render/mujoco_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace copac::render {
namespace {

void CheckFinite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("CameraSettings.") + name + " should be finite, got " +
                                std::to_string(value));
  }
}

// The median of the geoms' world coordinate `axis` (numpy's median: the mean of the middle two).
double GeomMedian(const mjModel* m, const mjData* d, int axis) {
  if (m->ngeom == 0) return 0.0;
  std::vector<double> v(m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) v[g] = d->geom_xpos[3 * g + axis];
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

void CameraSettings::Validate() const {
  if (lookat_body_id < -1) {
    throw std::invalid_argument("CameraSettings.lookat_body_id should be -1 (none) or a body id, got " +
                                std::to_string(lookat_body_id));
  }
  if (camera_id < -1) {
    throw std::invalid_argument("CameraSettings.camera_id should be -1 (free) or a camera id, got " +
                                std::to_string(camera_id));
  }
  for (int i = 0; i < 3; ++i) CheckFinite(lookat[i], "lookat");
  CheckFinite(distance, "distance");
  CheckFinite(azimuth, "azimuth");
  CheckFinite(elevation, "elevation");
}

void RenderSettings::Validate() const {
  for (auto [value, name] : {std::pair{width, "width"}, std::pair{height, "height"}}) {
    if (value < 1 || value > 4096) {
      throw std::invalid_argument(std::string("RenderSettings.") + name + " should be in [1, 4096], got " +
                                  std::to_string(value));
    }
  }
  camera.Validate();
}

MujocoRenderer::MujocoRenderer(const mjModel* model, const RenderSettings& settings)
    : settings_(settings), model_(model) {
  settings_.Validate();
  if (settings_.camera.camera_id >= model->ncam) {
    throw std::invalid_argument("CameraSettings.camera_id should be -1 or < " + std::to_string(model->ncam) +
                                " (the model's cameras), got " + std::to_string(settings_.camera.camera_id));
  }
  if (settings_.camera.lookat_body_id >= model->nbody) {
    throw std::invalid_argument("CameraSettings.lookat_body_id should be -1 or < " + std::to_string(model->nbody) +
                                " (the model's bodies), got " + std::to_string(settings_.camera.lookat_body_id));
  }
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjv_defaultPerturb(&perturb_);
  mjr_defaultContext(&gl_);
  // mjr_makeContext sizes the offscreen buffer from vis.global.off{width,height}; a copy of the
  // model carries the frame's size so that the task's own model stays untouched
  mjModel* sized = mj_copyModel(nullptr, model);
  sized->vis.global.offwidth = settings_.width;
  sized->vis.global.offheight = settings_.height;
  mjv_makeScene(sized, &scene_, 1000);
  mjr_makeContext(sized, &gl_, mjFONTSCALE_150);
  mj_deleteModel(sized);
  mjr_setBuffer(mjFB_OFFSCREEN, &gl_);
  if (gl_.currentBuffer != mjFB_OFFSCREEN || gl_.offWidth < settings_.width || gl_.offHeight < settings_.height) {
    mjr_freeContext(&gl_);
    mjv_freeScene(&scene_);
    throw RenderUnavailable("headless OpenGL unavailable: MuJoCo could not make a " + std::to_string(settings_.width) +
                            "x" + std::to_string(settings_.height) + " offscreen framebuffer");
  }
}

MujocoRenderer::~MujocoRenderer() {
  context_.MakeCurrent();
  mjr_freeContext(&gl_);
  mjv_freeScene(&scene_);
}

void MujocoRenderer::Render(const mjData* data, uint8_t* rgb) {
  context_.MakeCurrent();
  const CameraSettings& c = settings_.camera;
  if (c.camera_id >= 0) {
    camera_.type = mjCAMERA_FIXED;
    camera_.fixedcamid = c.camera_id;
  } else if (c.model_free_camera) {
    mjv_defaultFreeCamera(model_, &camera_);
  } else if (!camera_placed_) {
    // Gymnasium places its free camera once, from the state of the first frame
    camera_.type = mjCAMERA_FREE;
    camera_.fixedcamid = -1;
    for (int i = 0; i < 3; ++i) {
      camera_.lookat[i] = c.lookat_body_id >= 0  ? data->xpos[3 * c.lookat_body_id + i]
                          : c.lookat_geom_median ? GeomMedian(model_, data, i)
                                                 : c.lookat[i];
    }
    camera_.distance = c.distance > 0 ? c.distance : model_->stat.extent;
    camera_.azimuth = c.azimuth;
    camera_.elevation = c.elevation;
  }
  camera_placed_ = true;
  // mjv_updateScene only reads the state; its signature predates const-correctness
  mjv_updateScene(model_, const_cast<mjData*>(data), &option_, &perturb_, &camera_, mjCAT_ALL, &scene_);
  const mjrRect viewport = {0, 0, settings_.width, settings_.height};
  mjr_render(viewport, &scene_, &gl_);
  mjr_readPixels(rgb, nullptr, viewport, &gl_);
  // GL's rows run bottom-up; frames run top-down
  const size_t row = 3 * static_cast<size_t>(settings_.width);
  uint8_t* top = rgb;
  uint8_t* bottom = rgb + row * (settings_.height - 1);
  for (; top < bottom; top += row, bottom -= row) std::swap_ranges(top, top + row, bottom);
}

}  // namespace copac::render
