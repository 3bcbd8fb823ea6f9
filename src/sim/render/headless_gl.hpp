// naowalk::sim::HeadlessGl — an OpenGL context without a display (issue 16), for MuJoCo's offscreen renderer.
//
// EGL on Mesa's surfaceless platform (EGL_PLATFORM_SURFACELESS_MESA): no X server, no window, no surface;
// the context is made current with EGL_NO_SURFACE and MuJoCo renders into its own framebuffer object
// (mjFB_OFFSCREEN). libEGL is opened with dlopen at run time, not linked: naowalk-sim and every
// physics-only program start and run on a machine without GL libraries, and only a rendering run finds out
// (with a message naming what is missing). libmujoco loads the GL functions itself in mjr_makeContext.
//
// One context per object, current on the thread that created it; render from that thread only.
#pragma once

#include <memory>
#include <string>

namespace naowalk::sim {

class HeadlessGl {
 public:
  /// A current context, or nullptr with `why` saying what is missing (library, extension, EGL error).
  static std::unique_ptr<HeadlessGl> create(std::string& why);
  ~HeadlessGl();
  HeadlessGl(const HeadlessGl&) = delete;
  HeadlessGl& operator=(const HeadlessGl&) = delete;

  /// Make this context current on the calling thread again (after another context was used).
  bool makeCurrent() noexcept;
  /// "EGL <vendor> <version>" for reports.
  const std::string& description() const noexcept { return description_; }

 private:
  HeadlessGl() = default;
  struct Egl;
  std::unique_ptr<Egl> egl_;
  std::string description_;
};

}  // namespace naowalk::sim
