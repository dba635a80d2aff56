// An off-screen OpenGL context (OSMesa or EGL surfaceless) driving a vtkGenericOpenGLRenderWindow.
#pragma once

#include <memory>
#include <string>

#include "render/render.hpp"

class vtkGenericOpenGLRenderWindow;

namespace sph::render::detail {

// Owns one GL context and one vtkGenericOpenGLRenderWindow bound to it. The window's
// MakeCurrent/IsCurrent/Frame events are served by this context, so several of these may coexist.
class OffscreenContext {
 public:
  OffscreenContext(Backend backend, int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  vtkGenericOpenGLRenderWindow* window() const;
  void make_current();
  bool is_current() const;
  Backend backend() const;
  // "OSMesa 3.3 (Core Profile) Mesa 22.3.6 llvmpipe ..." once the first frame has been rendered.
  std::string describe() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throws RenderError unless this executable carries the GL shims and its gl* symbols come from the
// library the backend needs (libOSMesa for OSMesa, glvnd for EGL).
void check_link_setup(Backend backend);

const char* to_string(Backend backend);

}  // namespace sph::render::detail
