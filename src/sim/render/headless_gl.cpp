#include "headless_gl.hpp"

#if NAOWALK_SIM_HAVE_EGL
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>
#endif

#include <cstdio>

namespace naowalk::sim {

#if NAOWALK_SIM_HAVE_EGL

// The EGL entry points this file uses, from the dlopen'ed library (see the header for why not linked).
struct HeadlessGl::Egl {
  void* lib = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  PFNEGLGETPROCADDRESSPROC getProcAddress = nullptr;
  PFNEGLGETDISPLAYPROC getDisplay = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLTERMINATEPROC terminate = nullptr;
  PFNEGLQUERYSTRINGPROC queryString = nullptr;
  PFNEGLCHOOSECONFIGPROC chooseConfig = nullptr;
  PFNEGLBINDAPIPROC bindApi = nullptr;
  PFNEGLCREATECONTEXTPROC createContext = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroyContext = nullptr;
  PFNEGLMAKECURRENTPROC makeCurrent = nullptr;
  PFNEGLGETERRORPROC getError = nullptr;
  PFNEGLRELEASETHREADPROC releaseThread = nullptr;

  ~Egl() {
    if (display != EGL_NO_DISPLAY) {
      if (makeCurrent) makeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context != EGL_NO_CONTEXT && destroyContext) destroyContext(display, context);
      if (terminate) terminate(display);
    }
    if (releaseThread) releaseThread();
    // libEGL stays loaded: Mesa registers atexit handlers and thread-local state that must outlive us.
  }
};

namespace {
template <class F>
bool load(void* lib, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(lib, name));
  return f != nullptr;
}
std::string hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof(b), "0x%04x", v);
  return b;
}
}  // namespace

std::unique_ptr<HeadlessGl> HeadlessGl::create(std::string& why) {
  std::unique_ptr<HeadlessGl> gl(new HeadlessGl);
  gl->egl_ = std::make_unique<Egl>();
  Egl& e = *gl->egl_;
  e.lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_GLOBAL);
  if (!e.lib) {
    why = "libEGL.so.1 not found (install libegl1 and libegl-mesa0, Mesa's EGL)";
    return nullptr;
  }
  if (!load(e.lib, "eglGetProcAddress", e.getProcAddress) || !load(e.lib, "eglGetDisplay", e.getDisplay) ||
      !load(e.lib, "eglInitialize", e.initialize) || !load(e.lib, "eglTerminate", e.terminate) ||
      !load(e.lib, "eglQueryString", e.queryString) || !load(e.lib, "eglChooseConfig", e.chooseConfig) ||
      !load(e.lib, "eglBindAPI", e.bindApi) || !load(e.lib, "eglCreateContext", e.createContext) ||
      !load(e.lib, "eglDestroyContext", e.destroyContext) || !load(e.lib, "eglMakeCurrent", e.makeCurrent) ||
      !load(e.lib, "eglGetError", e.getError) || !load(e.lib, "eglReleaseThread", e.releaseThread)) {
    why = "libEGL.so.1 lacks an EGL 1.4 entry point";
    return nullptr;
  }
  // The surfaceless platform needs no display server; the default display (X11/Wayland) is the fallback
  // for an EGL without EGL_MESA_platform_surfaceless.
  const char* client_ext = e.queryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const auto getPlatformDisplay =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(e.getProcAddress("eglGetPlatformDisplayEXT"));
  if (client_ext && std::string(client_ext).find("EGL_MESA_platform_surfaceless") != std::string::npos &&
      getPlatformDisplay)
    e.display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (e.display == EGL_NO_DISPLAY) e.display = e.getDisplay(EGL_DEFAULT_DISPLAY);
  EGLint major = 0, minor = 0;
  if (e.display == EGL_NO_DISPLAY || !e.initialize(e.display, &major, &minor)) {
    why = "no EGL display (Mesa's surfaceless platform missing? install libegl-mesa0 and libgl1-mesa-dri), "
          "EGL error " + hex(static_cast<unsigned>(e.getError()));
    e.display = EGL_NO_DISPLAY;
    return nullptr;
  }
  // MuJoCo draws into its own framebuffer object (mjFB_OFFSCREEN), so the config only has to give a desktop
  // OpenGL context. EGL_SURFACE_TYPE defaults to EGL_WINDOW_BIT, which the surfaceless platform has none of.
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                   EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  if (!e.chooseConfig(e.display, config_attribs, &config, 1, &n) || n < 1) {
    why = "EGL has no 8-bit RGB/24-bit depth desktop OpenGL config, EGL error " +
          hex(static_cast<unsigned>(e.getError()));
    return nullptr;
  }
  if (!e.bindApi(EGL_OPENGL_API)) {
    why = "EGL cannot bind desktop OpenGL, EGL error " + hex(static_cast<unsigned>(e.getError()));
    return nullptr;
  }
  e.context = e.createContext(e.display, config, EGL_NO_CONTEXT, nullptr);
  if (e.context == EGL_NO_CONTEXT) {
    why = "eglCreateContext failed, EGL error " + hex(static_cast<unsigned>(e.getError()));
    return nullptr;
  }
  if (!gl->makeCurrent()) {
    why = "eglMakeCurrent without a surface failed (EGL_KHR_surfaceless_context missing?), EGL error " +
          hex(static_cast<unsigned>(e.getError()));
    return nullptr;
  }
  const char* vendor = e.queryString(e.display, EGL_VENDOR);
  gl->description_ = std::string("EGL ") + std::to_string(major) + "." + std::to_string(minor) + " (" +
                     (vendor ? vendor : "?") + ")";
  return gl;
}

bool HeadlessGl::makeCurrent() noexcept {
  return egl_ && egl_->makeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context) == EGL_TRUE;
}

HeadlessGl::~HeadlessGl() = default;

#else  // built without the EGL headers

struct HeadlessGl::Egl {};

std::unique_ptr<HeadlessGl> HeadlessGl::create(std::string& why) {
  why = "naowalk-sim was built without rendering: the EGL headers (EGL/egl.h, Debian package libegl-dev) "
        "were missing at configure time or NAOWALK_SIM_RENDER was OFF; install them (tools/install-deps.sh) "
        "and re-run cmake";
  return nullptr;
}
bool HeadlessGl::makeCurrent() noexcept { return false; }
HeadlessGl::~HeadlessGl() = default;

#endif

}  // namespace naowalk::sim
