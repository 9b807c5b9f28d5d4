#include "render/egl_context.h"

#include <dlfcn.h>

#include <cstring>
#include <mutex>

#include <EGL/egl.h>
#include <EGL/eglext.h>

namespace copac::render {
namespace {

// The EGL entry points this file uses, resolved once from libEGL.so.1.
struct EglApi {
  PFNEGLGETPROCADDRESSPROC get_proc_address = nullptr;
  PFNEGLGETERRORPROC get_error = nullptr;
  PFNEGLQUERYSTRINGPROC query_string = nullptr;
  PFNEGLGETDISPLAYPROC get_display = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLTERMINATEPROC terminate = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC get_current_context = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display = nullptr;  // may stay null
  PFNEGLQUERYDEVICESEXTPROC query_devices = nullptr;               // may stay null
  std::string error;                                               // why loading failed, empty if it did not
};

template <typename F>
bool Resolve(void* lib, const char* name, F& out) {
  out = reinterpret_cast<F>(dlsym(lib, name));
  return out != nullptr;
}

const EglApi& Api() {
  static EglApi api;
  static std::once_flag once;
  std::call_once(once, [] {
    // RTLD_GLOBAL: MuJoCo's own GL loader then finds eglGetProcAddress in the process
    void* lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_GLOBAL);
    if (lib == nullptr) {
      api.error =
          std::string("cannot load libEGL.so.1 (") + dlerror() + "); on Debian install libegl1 and libgl1-mesa-dri";
      return;
    }
    bool ok = Resolve(lib, "eglGetProcAddress", api.get_proc_address) && Resolve(lib, "eglGetError", api.get_error) &&
              Resolve(lib, "eglQueryString", api.query_string) && Resolve(lib, "eglGetDisplay", api.get_display) &&
              Resolve(lib, "eglInitialize", api.initialize) && Resolve(lib, "eglTerminate", api.terminate) &&
              Resolve(lib, "eglChooseConfig", api.choose_config) && Resolve(lib, "eglBindAPI", api.bind_api) &&
              Resolve(lib, "eglCreateContext", api.create_context) &&
              Resolve(lib, "eglDestroyContext", api.destroy_context) &&
              Resolve(lib, "eglMakeCurrent", api.make_current) &&
              Resolve(lib, "eglGetCurrentContext", api.get_current_context);
    if (!ok) {
      api.error = "libEGL.so.1 lacks an EGL 1.4 entry point";
      return;
    }
    api.get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(api.get_proc_address("eglGetPlatformDisplayEXT"));
    api.query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(api.get_proc_address("eglQueryDevicesEXT"));
  });
  return api;
}

bool HasExtension(const char* extensions, const char* name) {
  if (extensions == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = std::strstr(extensions, name); p != nullptr; p = std::strstr(p + n, name)) {
    if ((p == extensions || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

std::string Failure(const EglApi& api, const char* step) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", api.get_error());
  return std::string("headless OpenGL unavailable: ") + step + " failed (EGL error " + code +
         "); on Debian install libegl1 and libgl1-mesa-dri";
}

// Surfaceless Mesa first (works without X and without a GPU), then a device, then the default.
EGLDisplay OpenDisplay(const EglApi& api) {
  const char* client_extensions = api.query_string(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (api.get_platform_display != nullptr && HasExtension(client_extensions, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay display = api.get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display != EGL_NO_DISPLAY && api.initialize(display, nullptr, nullptr)) return display;
  }
  if (api.get_platform_display != nullptr && api.query_devices != nullptr &&
      HasExtension(client_extensions, "EGL_EXT_platform_device")) {
    EGLDeviceEXT device;
    EGLint count = 0;
    if (api.query_devices(1, &device, &count) && count > 0) {
      EGLDisplay display = api.get_platform_display(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
      if (display != EGL_NO_DISPLAY && api.initialize(display, nullptr, nullptr)) return display;
    }
  }
  EGLDisplay display = api.get_display(EGL_DEFAULT_DISPLAY);
  if (display != EGL_NO_DISPLAY && api.initialize(display, nullptr, nullptr)) return display;
  throw RenderUnavailable(Failure(api, "eglInitialize"));
}

}  // namespace

EglContext::EglContext() {
  const EglApi& api = Api();
  if (!api.error.empty()) throw RenderUnavailable("headless OpenGL unavailable: " + api.error);
  EGLDisplay display = OpenDisplay(api);
  display_ = display;
  if (!HasExtension(api.query_string(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    api.terminate(display);
    throw RenderUnavailable("headless OpenGL unavailable: the EGL display lacks EGL_KHR_surfaceless_context");
  }
  // EGL_SURFACE_TYPE defaults to windows, which the surfaceless platform has none of
  const EGLint config_attributes[] = {
      EGL_SURFACE_TYPE,    EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24,
      EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,  EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!api.choose_config(display, config_attributes, &config, 1, &count) || count < 1) {
    const std::string message = Failure(api, "eglChooseConfig (RGB8, depth 24, desktop OpenGL)");
    api.terminate(display);
    throw RenderUnavailable(message);
  }
  // MuJoCo 2.2 draws with the compatibility profile (fixed-function calls), EGL's default
  if (!api.bind_api(EGL_OPENGL_API)) {
    const std::string message = Failure(api, "eglBindAPI(EGL_OPENGL_API)");
    api.terminate(display);
    throw RenderUnavailable(message);
  }
  EGLContext context = api.create_context(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT) {
    const std::string message = Failure(api, "eglCreateContext");
    api.terminate(display);
    throw RenderUnavailable(message);
  }
  context_ = context;
  MakeCurrent();
}

EglContext::~EglContext() {
  const EglApi& api = Api();
  if (api.get_current_context() == context_) {
    api.make_current(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  api.destroy_context(display_, context_);
  // the display is shared by every context of the process (EGL counts nothing), so it stays up
}

void EglContext::MakeCurrent() {
  const EglApi& api = Api();
  if (api.get_current_context() == context_) return;
  if (!api.make_current(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    throw RenderUnavailable(Failure(api, "eglMakeCurrent"));
  }
}

std::string EglContext::Description() {
  MakeCurrent();
  using GetString = const unsigned char* (*)(unsigned int);
  auto get_string = reinterpret_cast<GetString>(Api().get_proc_address("glGetString"));
  if (get_string == nullptr) return "unknown GL";
  auto text = [&](unsigned int name) {
    const unsigned char* s = get_string(name);
    return s == nullptr ? std::string("?") : std::string(reinterpret_cast<const char*>(s));
  };
  return text(0x1F00) + " / " + text(0x1F01) + " / " + text(0x1F02);  // GL_VENDOR, GL_RENDERER, GL_VERSION
}

}  // namespace copac::render
