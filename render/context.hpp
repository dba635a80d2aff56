// An off-screen OpenGL context (OSMesa or EGL surfaceless) driving a vtkGenericOpenGLRenderWindow.
#pragma once

#include <memory>
#include <string>
#include <string_view>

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

// VTK never prints to the user's terminal: from the first call on (done by every OffscreenContext
// and clear_vtk_errors, and re-asserted by each), VTK's output window and its logger write
// nowhere; errors are kept (warnings and debug text are dropped) until throw_on_vtk_error
// reports them.
void capture_vtk_messages();
// Forgets the VTK errors captured so far (called before each frame and chart).
void clear_vtk_errors();
// Throws RenderError("sph::render: <what>: <VTK's message>") if VTK reported an error since the
// last clear_vtk_errors or throw_on_vtk_error call, and forgets it.
void throw_on_vtk_error(std::string_view what);

}  // namespace sph::render::detail
