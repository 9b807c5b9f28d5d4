// RGB frames of a MuJoCo model's state, drawn offscreen on a headless EGL context.
//
// Nothing here runs on the per-step path: a task steps without any GL, and a renderer is made
// (with its own context, scene and framebuffer) only when frames are asked for. Render writes
// into the caller's buffer; its CPU side (the scene update, the row flip) allocates nothing,
// while the GL driver may (Mesa's llvmpipe does, some 60 mallocs a frame).
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include <mujoco/mujoco.h>

#include "render/egl_context.h"

namespace copac::render {

// The camera a frame is drawn from. camera_id >= 0 is one of the model's cameras (fixed,
// tracking, as the model defines it); -1 is a free camera placed by the fields below, which
// default to Gymnasium's MujocoRenderer (looking at the median of the geoms' positions at the
// first frame, from the model's extent, azimuth 90, elevation -45).
struct CameraSettings {
  int camera_id = -1;
  // MuJoCo's own free camera (mjv_defaultFreeCamera: the model's centre and extent, its
  // visual azimuth and elevation), what mujoco.Renderer and so MyoSuite draw from; overrides
  // the fields below
  bool model_free_camera = false;
  bool lookat_geom_median = true;  // else `lookat`, or the body below
  int lookat_body_id = -1;         // >= 0: look at this body's position at the first frame
  std::array<double, 3> lookat = {0.0, 0.0, 0.0};
  double distance = 0.0;     // <= 0: the model's statistical extent
  double azimuth = 90.0;     // degrees
  double elevation = -45.0;  // degrees
  // Throws std::invalid_argument naming the field unless finite (camera_id is checked against
  // the model by the renderer).
  void Validate() const;
};

struct RenderSettings {
  int width = 480;  // pixels, in [1, 4096]
  int height = 480;
  CameraSettings camera;
  void Validate() const;
};

class MujocoRenderer {
 public:
  // `model` must outlive the renderer; the model's own visual settings (colours, lights) are
  // used and its offscreen buffer is sized to the frame. Throws RenderUnavailable without GL,
  // std::invalid_argument for bad settings.
  MujocoRenderer(const mjModel* model, const RenderSettings& settings);
  ~MujocoRenderer();
  MujocoRenderer(const MujocoRenderer&) = delete;
  MujocoRenderer& operator=(const MujocoRenderer&) = delete;

  int width() const { return settings_.width; }
  int height() const { return settings_.height; }
  // The GL vendor / renderer / version this renderer draws with.
  std::string gl_description() { return context_.Description(); }

  // Draws `data` (a state of the model given to the constructor) into rgb: height x width x 3
  // bytes, top row first, as Gymnasium's rgb_array frames.
  void Render(const mjData* data, uint8_t* rgb);

 private:
  RenderSettings settings_;
  const mjModel* model_;
  EglContext context_;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption option_;
  mjvPerturb perturb_;
  mjrContext gl_;
  bool camera_placed_ = false;
};

}  // namespace copac::render
