// Executable-level shims that let Debian's X-only VTK 9.1 render without an X server.
//
// This file is linked as an object file into every executable that links sph_render (see
// render/CMakeLists.txt): the symbols must be defined in the executable itself so that they win the
// dynamic symbol lookup over libGLEW's and libGL's definitions for the calls made from VTK's and
// GLEW's shared libraries. A static-library member would never be pulled in for them.
//
// - glewInit: Debian's GLEW is the GLX build. Without a GLX display it returns
//   GLEW_ERROR_NO_GLX_DISPLAY (4) or GLEW_ERROR_GLX_VERSION_11_ONLY (3) *after* loading all the GL
//   function pointers, and VTK then refuses the context. We call the real glewInit and map those
//   two codes to GLEW_OK.
// - glXGetProcAddressARB / glXGetProcAddress: GLEW loads its pointers with them. We forward to the
//   off-screen API whose context is current (OSMesa or EGL), falling back to the real GLX function,
//   and answer nullptr for glX* names while an off-screen context is current.
#include <dlfcn.h>

namespace {

using ProcFn = void (*)();
using GetProcFn = ProcFn (*)(const unsigned char*);
using GetProcCharFn = ProcFn (*)(const char*);
using CurrentFn = void* (*)();
using GlewInitFn = unsigned int (*)();

template <typename F>
F lookup(void* handle, const char* name) {
  return reinterpret_cast<F>(dlsym(handle, name));
}

ProcFn forward_get_proc(const unsigned char* name, const char* glx_name) {
  const char* cname = reinterpret_cast<const char*>(name);
  if (cname == nullptr) return nullptr;
  // No GLX entry points: there is no GLX context. (Mesa's eglGetProcAddress would hand out a GL
  // dispatch stub for any "gl..." name, and GLEW would then call glXGetCurrentDisplay through it.)
  if (cname[0] == 'g' && cname[1] == 'l' && cname[2] == 'X') return nullptr;
  // OSMesa first: in an executable linked with sph_render it owns the gl* symbols.
  static const auto osmesa_current = lookup<CurrentFn>(RTLD_DEFAULT, "OSMesaGetCurrentContext");
  static const auto osmesa_get = lookup<GetProcCharFn>(RTLD_DEFAULT, "OSMesaGetProcAddress");
  if (osmesa_current && osmesa_get && osmesa_current() != nullptr) return osmesa_get(cname);
  static const auto egl_current = lookup<CurrentFn>(RTLD_DEFAULT, "eglGetCurrentContext");
  static const auto egl_get = lookup<GetProcCharFn>(RTLD_DEFAULT, "eglGetProcAddress");
  if (egl_current && egl_get && egl_current() != nullptr) return egl_get(cname);
  const auto glx_get = lookup<GetProcFn>(RTLD_NEXT, glx_name);
  return glx_get ? glx_get(name) : nullptr;
}

}  // namespace

extern "C" {

// Marker the renderer looks up at run time to check that the shims made it into the executable.
__attribute__((visibility("default"), used)) int sph_render_gl_shim_present() { return 1; }

__attribute__((visibility("default"), used)) unsigned int glewInit() {
  static const auto real = lookup<GlewInitFn>(RTLD_NEXT, "glewInit");
  if (real == nullptr) return 1;  // GLEW_ERROR_NO_GL_VERSION
  const unsigned int code = real();
  // 3 = GLEW_ERROR_GLX_VERSION_11_ONLY, 4 = GLEW_ERROR_NO_GLX_DISPLAY: GL itself is loaded.
  if (code == 3 || code == 4) return 0;  // GLEW_OK
  return code;
}

__attribute__((visibility("default"), used)) ProcFn glXGetProcAddressARB(
    const unsigned char* name) {
  return forward_get_proc(name, "glXGetProcAddressARB");
}

__attribute__((visibility("default"), used)) ProcFn glXGetProcAddress(const unsigned char* name) {
  return forward_get_proc(name, "glXGetProcAddress");
}

}  // extern "C"
