#include "render/context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <vtkAutoInit.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include <cctype>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

// Object factories of the modules this library renders with (normally done by vtk_module_autoinit).
VTK_MODULE_INIT(vtkRenderingOpenGL2);
VTK_MODULE_INIT(vtkRenderingFreeType);
VTK_MODULE_INIT(vtkRenderingContextOpenGL2);
VTK_MODULE_INIT(vtkInteractionStyle);  // vtkContextView asks for a default interactor style

namespace sph::render::detail {

namespace {

// OSMesa is looked up at run time, not linked: an executable linked for EGL must not carry
// libOSMesa (it would take over every gl* symbol). In an OSMesa executable the symbols are already
// loaded.
struct OSMesaApi {
  using CreateAttribs = OSMesaContext (*)(const int*, OSMesaContext);
  using MakeCurrent = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
  using Destroy = void (*)(OSMesaContext);
  using GetCurrent = OSMesaContext (*)();
  using GetProc = void (*(*)(const char*))();
  CreateAttribs create = nullptr;
  MakeCurrent make_current = nullptr;
  Destroy destroy = nullptr;
  GetCurrent get_current = nullptr;
  GetProc get_proc = nullptr;

  static const OSMesaApi& get() {
    static const OSMesaApi api = [] {
      OSMesaApi a;
      a.create = reinterpret_cast<CreateAttribs>(dlsym(RTLD_DEFAULT, "OSMesaCreateContextAttribs"));
      a.make_current = reinterpret_cast<MakeCurrent>(dlsym(RTLD_DEFAULT, "OSMesaMakeCurrent"));
      a.destroy = reinterpret_cast<Destroy>(dlsym(RTLD_DEFAULT, "OSMesaDestroyContext"));
      a.get_current = reinterpret_cast<GetCurrent>(dlsym(RTLD_DEFAULT, "OSMesaGetCurrentContext"));
      a.get_proc = reinterpret_cast<GetProc>(dlsym(RTLD_DEFAULT, "OSMesaGetProcAddress"));
      return a;
    }();
    return api;
  }
  bool complete() const { return create && make_current && destroy && get_current && get_proc; }
};

std::string object_of(const void* address) {
  Dl_info info{};
  if (address == nullptr || dladdr(address, &info) == 0 || info.dli_fname == nullptr) return {};
  return info.dli_fname;
}

std::string egl_error_text(EGLint code) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(code));
  return buf;
}

// VTK's errors since the last check, cleaned of file names, addresses and colour codes.
struct VtkErrors {
  std::mutex mutex;
  std::vector<std::string> messages;

  static VtkErrors& get() {
    static VtkErrors errors;
    return errors;
  }
  void add(const std::string& raw) {
    // "ERROR: In /path/vtkContext2D.cxx, line 180\nvtkContext2D (0x55d1...): Attempted ...\n\n"
    // becomes "vtkContext2D: Attempted ...".
    static const std::regex location(R"(^\s*(ERROR|Warning|Generic Warning): In [^\n]*\n)");
    static const std::regex address(R"( \(0x[0-9a-fA-F]+\))");
    static const std::regex escape("\x1b\\[[0-9;]*m");
    std::string text = std::regex_replace(raw, location, "");
    text = std::regex_replace(text, address, "");
    text = std::regex_replace(text, escape, "");
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    if (text.empty()) return;
    const std::lock_guard<std::mutex> lock(mutex);
    // The logger and the output window both see an error of vtkErrorMacro: keep it once.
    if (messages.empty() || messages.back() != text) messages.push_back(text);
  }
};

// An output window that keeps errors and drops everything else, so nothing reaches stdout/stderr.
class CapturingOutputWindow : public vtkOutputWindow {
 public:
  static CapturingOutputWindow* New();
  vtkTypeMacro(CapturingOutputWindow, vtkOutputWindow) void DisplayText(const char* text) override {
    if (text != nullptr && GetCurrentMessageType() == MESSAGE_TYPE_ERROR) {
      VtkErrors::get().add(text);
    }
  }
};
vtkStandardNewMacro(CapturingOutputWindow)

    void on_vtk_log(void*, const vtkLogger::Message& message) {
  if (message.message != nullptr && message.verbosity <= vtkLogger::VERBOSITY_ERROR) {
    VtkErrors::get().add(message.message);
  }
}

}  // namespace

void capture_vtk_messages() {
  static vtkSmartPointer<CapturingOutputWindow> window;
  static std::once_flag once;
  std::call_once(once, [] {
    window = vtkSmartPointer<CapturingOutputWindow>::New();
    // vtkLogger (loguru) prints errors to stderr with colour codes by itself: collect what it
    // reports (vtkLog calls that bypass the output window included); stderr is silenced below.
    vtkLogger::AddCallback("sph-render", &on_vtk_log, nullptr, vtkLogger::VERBOSITY_ERROR);
  });
  // Each time: whoever swapped the output window or the logger's stderr level in between (a .vtu
  // reader restoring "its" settings) does not bring VTK's terminal output back.
  if (vtkOutputWindow::GetInstance() != window.Get()) vtkOutputWindow::SetInstance(window);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

void clear_vtk_errors() {
  capture_vtk_messages();
  VtkErrors& errors = VtkErrors::get();
  const std::lock_guard<std::mutex> lock(errors.mutex);
  errors.messages.clear();
}

void throw_on_vtk_error(std::string_view what) {
  VtkErrors& errors = VtkErrors::get();
  std::string text;
  {
    const std::lock_guard<std::mutex> lock(errors.mutex);
    for (const std::string& m : errors.messages) text += (text.empty() ? "" : "; ") + m;
    errors.messages.clear();
  }
  if (!text.empty()) throw RenderError("sph::render: " + std::string(what) + ": VTK: " + text);
}

const char* to_string(Backend backend) { return backend == Backend::OSMesa ? "OSMesa" : "EGL"; }

void check_link_setup(Backend backend) {
  void* marker = dlsym(RTLD_DEFAULT, "sph_render_gl_shim_present");
  void* glew = dlsym(RTLD_DEFAULT, "glewInit");
  void* glx = dlsym(RTLD_DEFAULT, "glXGetProcAddressARB");
  const std::string exe = object_of(marker);
  if (marker == nullptr || object_of(glew) != exe || object_of(glx) != exe) {
    throw RenderError(
        "sph::render: the glewInit/glXGetProcAddress shims are not in this executable's dynamic "
        "symbol table (glewInit comes from '" +
        object_of(glew) +
        "'). Link the executable with the CMake target sph_render (or sph_render_egl), which adds "
        "render/gl_shim.cpp as an object file; without it VTK would write black images.");
  }
  const std::string gl = object_of(dlsym(RTLD_DEFAULT, "glGetString"));
  const bool osmesa_owns_gl = gl.find("libOSMesa") != std::string::npos;
  if (backend == Backend::OSMesa && !osmesa_owns_gl) {
    throw RenderError(
        "sph::render: OSMesa backend requested, but gl* symbols resolve to '" + gl +
        "', not libOSMesa. libOSMesa must come before glvnd's libGL/libOpenGL in the link order: "
        "link the executable with sph_render (not sph_render_egl), or choose Backend::EGL.");
  }
  if (backend == Backend::EGL && osmesa_owns_gl) {
    throw RenderError(
        "sph::render: EGL backend requested, but this executable is linked with libOSMesa ahead of "
        "glvnd, so every gl* call goes to OSMesa. Link with sph_render_egl for EGL, or use "
        "Backend::OSMesa.");
  }
}

struct OffscreenContext::Impl {
  Backend backend;
  int width, height;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkCallbackCommand> callback;
  // OSMesa
  OSMesaContext osmesa = nullptr;
  std::vector<unsigned char> buffer;
  // EGL
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext egl = EGL_NO_CONTEXT;
  EGLSurface surface = EGL_NO_SURFACE;

  void create_osmesa() {
    const OSMesaApi& api = OSMesaApi::get();
    if (!api.complete()) {
      throw RenderError(
          "sph::render: OSMesa backend requested but libOSMesa is not loaded in this executable "
          "(link with the CMake target sph_render)");
    }
    const int core[] = {OSMESA_FORMAT,
                        OSMESA_RGBA,
                        OSMESA_DEPTH_BITS,
                        24,
                        OSMESA_STENCIL_BITS,
                        8,
                        OSMESA_PROFILE,
                        OSMESA_CORE_PROFILE,
                        OSMESA_CONTEXT_MAJOR_VERSION,
                        3,
                        OSMESA_CONTEXT_MINOR_VERSION,
                        2,
                        0};
    osmesa = api.create(core, nullptr);
    if (osmesa == nullptr) {
      throw RenderError(
          "sph::render: OSMesaCreateContextAttribs failed for an OpenGL 3.2 core "
          "context (is Mesa's libOSMesa8 with llvmpipe installed?)");
    }
    buffer.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 0);
  }

  void create_egl() {
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) {
      throw RenderError("sph::render: EGL has no eglGetPlatformDisplayEXT (no Mesa EGL vendor?)");
    }
    display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || eglInitialize(display, &major, &minor) != EGL_TRUE) {
      throw RenderError(
          "sph::render: cannot initialise an EGL display on Mesa's surfaceless "
          "platform (EGL error " +
          egl_error_text(eglGetError()) + ")");
    }
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                     EGL_PBUFFER_BIT,
                                     EGL_RED_SIZE,
                                     8,
                                     EGL_GREEN_SIZE,
                                     8,
                                     EGL_BLUE_SIZE,
                                     8,
                                     EGL_ALPHA_SIZE,
                                     8,
                                     EGL_DEPTH_SIZE,
                                     24,
                                     EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT,
                                     EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (eglChooseConfig(display, config_attribs, &config, 1, &count) != EGL_TRUE || count < 1) {
      throw RenderError("sph::render: no EGL config with an RGBA8 pbuffer and OpenGL (error " +
                        egl_error_text(eglGetError()) + ")");
    }
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
      throw RenderError("sph::render: eglBindAPI(EGL_OPENGL_API) failed");
    }
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                      3,
                                      EGL_CONTEXT_MINOR_VERSION,
                                      2,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
    egl = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
    if (egl == EGL_NO_CONTEXT) {
      throw RenderError("sph::render: eglCreateContext (OpenGL 3.2 core) failed (error " +
                        egl_error_text(eglGetError()) + ")");
    }
    const EGLint surface_attribs[] = {EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE};
    surface = eglCreatePbufferSurface(display, config, surface_attribs);
    if (surface == EGL_NO_SURFACE) {
      throw RenderError("sph::render: eglCreatePbufferSurface failed (error " +
                        egl_error_text(eglGetError()) + ")");
    }
  }

  void make_current() {
    if (backend == Backend::OSMesa) {
      const OSMesaApi& api = OSMesaApi::get();
      if (api.make_current(osmesa, buffer.data(), GL_UNSIGNED_BYTE, width, height) != GL_TRUE) {
        throw RenderError("sph::render: OSMesaMakeCurrent failed");
      }
    } else if (eglMakeCurrent(display, surface, surface, egl) != EGL_TRUE) {
      throw RenderError("sph::render: eglMakeCurrent failed (error " +
                        egl_error_text(eglGetError()) + ")");
    }
  }

  bool is_current() const {
    if (backend == Backend::OSMesa) return OSMesaApi::get().get_current() == osmesa;
    return eglGetCurrentContext() == egl;
  }

  void destroy() {
    if (backend == Backend::OSMesa) {
      if (osmesa != nullptr) OSMesaApi::get().destroy(osmesa);
      osmesa = nullptr;
    } else if (display != EGL_NO_DISPLAY) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (surface != EGL_NO_SURFACE) eglDestroySurface(display, surface);
      if (egl != EGL_NO_CONTEXT) eglDestroyContext(display, egl);
      // The display is shared process-wide by Mesa; leave it initialised.
      surface = EGL_NO_SURFACE;
      egl = EGL_NO_CONTEXT;
    }
  }

  static void on_event(vtkObject*, unsigned long event, void* client, void* call) {
    auto* self = static_cast<Impl*>(client);
    if (event == vtkCommand::WindowMakeCurrentEvent) {
      if (!self->is_current()) self->make_current();
    } else if (event == vtkCommand::WindowIsCurrentEvent) {
      *static_cast<bool*>(call) = self->is_current();
    }
  }
};

OffscreenContext::OffscreenContext(Backend backend, int width, int height)
    : impl_(std::make_unique<Impl>()) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    throw RenderError("sph::render: image size " + std::to_string(width) + "x" +
                      std::to_string(height) + " is outside 16..8192");
  }
  capture_vtk_messages();
  check_link_setup(backend);
  Impl& m = *impl_;
  m.backend = backend;
  m.width = width;
  m.height = height;
  if (backend == Backend::OSMesa) {
    m.create_osmesa();
  } else {
    m.create_egl();
  }
  try {
    m.make_current();
  } catch (...) {
    m.destroy();
    throw;
  }
  m.window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  m.callback->SetClientData(&m);
  m.callback->SetCallback(&Impl::on_event);
  m.window->AddObserver(vtkCommand::WindowMakeCurrentEvent, m.callback);
  m.window->AddObserver(vtkCommand::WindowIsCurrentEvent, m.callback);
  m.window->SetSize(width, height);
  m.window->SetMultiSamples(0);  // speed, and stable images for the regression tests
  m.window->SetOffScreenRendering(1);
  m.window->SetIsCurrent(true);
  m.window->SetReadyForRendering(true);
}

OffscreenContext::~OffscreenContext() {
  Impl& m = *impl_;
  try {
    if (m.window) {
      m.make_current();
      m.window->Finalize();  // release VTK's GL objects while their context is current
      m.window->SetReadyForRendering(false);
      m.window->SetIsCurrent(false);
      m.window->RemoveAllObservers();
      m.window = nullptr;
    }
  } catch (...) {
    // Destructors do not throw; the context goes away below anyway.
  }
  m.destroy();
}

vtkGenericOpenGLRenderWindow* OffscreenContext::window() const { return impl_->window; }

void OffscreenContext::make_current() {
  impl_->make_current();
  impl_->window->SetIsCurrent(true);
}

bool OffscreenContext::is_current() const { return impl_->is_current(); }

Backend OffscreenContext::backend() const { return impl_->backend; }

std::string OffscreenContext::describe() const {
  using GetString = const unsigned char* (*)(unsigned int);
  GetString get_string = nullptr;
  if (impl_->backend == Backend::OSMesa) {
    get_string = reinterpret_cast<GetString>(OSMesaApi::get().get_proc("glGetString"));
  } else {
    get_string = reinterpret_cast<GetString>(eglGetProcAddress("glGetString"));
  }
  if (get_string == nullptr || !is_current()) return to_string(impl_->backend);
  const auto* version = get_string(GL_VERSION);
  const auto* renderer = get_string(GL_RENDERER);
  std::string text = to_string(impl_->backend);
  if (version != nullptr) text += std::string(" ") + reinterpret_cast<const char*>(version);
  if (renderer != nullptr) text += std::string(", ") + reinterpret_cast<const char*>(renderer);
  return text;
}

}  // namespace sph::render::detail
