// A headless OpenGL context through EGL, for MuJoCo's offscreen renderer.
//
// libEGL is opened with dlopen when the first context is made, so that the core neither links
// GL nor needs a GL driver unless something is rendered. The display is Mesa's surfaceless
// platform when it exists (no X server, no GPU: llvmpipe), else the first EGL device, else the
// default display; the context is made current without a surface (EGL_KHR_surfaceless_context),
// since MuJoCo draws into its own framebuffer object.
#pragma once

#include <stdexcept>
#include <string>

namespace copac::render {

// No usable headless GL (libEGL missing, no display, no OpenGL context). Python: RuntimeError.
class RenderUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class EglContext {
 public:
  // Throws RenderUnavailable naming the step that failed.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes this context current on the calling thread (a no-op if it already is).
  void MakeCurrent();

  // The GL vendor, renderer and version strings, for messages and the docs.
  std::string Description();

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
};

}  // namespace copac::render
