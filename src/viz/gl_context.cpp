// SPDX-License-Identifier: GPL-3.0-or-later
#include "viz/gl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdlib>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

namespace {

// EGL and OSMesa are loaded at run time, not linked: MuJoCo's GL loader picks the first GL library
// it finds in the process, so only the one we use may be loaded.
class Library {
 public:
  // RTLD_NODELETE: the library stays loaded after dlclose. MuJoCo keeps the GL entry points it
  // looked up for the first context of the process; a library unloaded and loaded again at another
  // address would leave them dangling (a second render in one process, as from Python, failed
  // with "Default framebuffer is not complete, error 0x0", or worse).
  explicit Library(const char* name) : handle_(::dlopen(name, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE)) {}
  ~Library() {
    if (handle_) ::dlclose(handle_);
  }
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;
  explicit operator bool() const { return handle_ != nullptr; }
  template <class F>
  F get(const char* symbol) const {
    return handle_ ? reinterpret_cast<F>(::dlsym(handle_, symbol)) : nullptr;
  }

 private:
  void* handle_;
};

}  // namespace

struct OffscreenGlContext::Impl {
  std::unique_ptr<Library> egl, osmesaLib;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  OSMesaContext osmesa = nullptr;
  std::vector<unsigned char> osmesaBuffer;
  int width = 0, height = 0;

  bool makeEgl(std::string* why) {
    egl = std::make_unique<Library>("libEGL.so.1");
    if (!*egl) {
      *why = "EGL: libEGL.so.1 not found";
      egl.reset();
      return false;
    }
    auto getProc = egl->get<PFNEGLGETPROCADDRESSPROC>("eglGetProcAddress");
    auto initialize = egl->get<PFNEGLINITIALIZEPROC>("eglInitialize");
    auto chooseConfig = egl->get<PFNEGLCHOOSECONFIGPROC>("eglChooseConfig");
    auto bindApi = egl->get<PFNEGLBINDAPIPROC>("eglBindAPI");
    auto createContext = egl->get<PFNEGLCREATECONTEXTPROC>("eglCreateContext");
    auto makeCurrent = egl->get<PFNEGLMAKECURRENTPROC>("eglMakeCurrent");
    auto getPlatformDisplay =
        getProc ? reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(getProc("eglGetPlatformDisplayEXT")) : nullptr;
    if (!initialize || !chooseConfig || !bindApi || !createContext || !makeCurrent || !getPlatformDisplay) {
      *why = "EGL: no EGL_EXT_platform_base";
      egl.reset();
      return false;
    }
    display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY || !initialize(display, nullptr, nullptr)) {
      *why = "EGL: cannot open a surfaceless display";
      display = EGL_NO_DISPLAY;
      egl.reset();
      return false;
    }
    // Surfaceless Mesa may offer no config at all; then EGL_KHR_no_config_context applies.
    const EGLint attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = EGL_NO_CONFIG_KHR;
    EGLint count = 0;
    if (!chooseConfig(display, attributes, &config, 1, &count) || count < 1) config = EGL_NO_CONFIG_KHR;
    if (bindApi(EGL_OPENGL_API)) context = createContext(display, config, EGL_NO_CONTEXT, nullptr);
    if (context == EGL_NO_CONTEXT || !makeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      *why = "EGL: cannot make an OpenGL context current";
      releaseEgl();
      return false;
    }
    return true;
  }

  // The context is released and destroyed; the display is not terminated: it is the process's one
  // surfaceless display, the same handle for every context made after this one.
  void releaseEgl() {
    if (!egl) return;
    auto destroyContext = egl->get<PFNEGLDESTROYCONTEXTPROC>("eglDestroyContext");
    auto makeCurrent = egl->get<PFNEGLMAKECURRENTPROC>("eglMakeCurrent");
    if (display != EGL_NO_DISPLAY && makeCurrent) makeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context != EGL_NO_CONTEXT && destroyContext) destroyContext(display, context);
    context = EGL_NO_CONTEXT;
    display = EGL_NO_DISPLAY;
    egl.reset();
  }

  bool makeOsmesa(std::string* why) {
    osmesaLib = std::make_unique<Library>("libOSMesa.so.8");
    if (!*osmesaLib) osmesaLib = std::make_unique<Library>("libOSMesa.so.6");
    auto create =
        osmesaLib->get<OSMesaContext (*)(GLenum, GLint, GLint, GLint, OSMesaContext)>("OSMesaCreateContextExt");
    auto makeCurrent =
        osmesaLib->get<GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei)>("OSMesaMakeCurrent");
    if (!create || !makeCurrent) {
      *why += "; OSMesa: libOSMesa not found";
      osmesaLib.reset();
      return false;
    }
    osmesa = create(OSMESA_RGBA, 24, 8, 8, nullptr);
    osmesaBuffer.resize(static_cast<size_t>(width) * height * 4 + 64);
    if (!osmesa || !makeCurrent(osmesa, osmesaBuffer.data(), GL_UNSIGNED_BYTE, width, height)) {
      *why += "; OSMesa: cannot make a context current";
      return false;
    }
    return true;
  }

  ~Impl() {
    releaseEgl();
    if (osmesa && osmesaLib)
      if (auto destroy = osmesaLib->get<void (*)(OSMesaContext)>("OSMesaDestroyContext")) destroy(osmesa);
  }
};

std::optional<GlBackend> parseGlBackend(const std::string& name) {
  if (name.empty()) return GlBackend::Any;
  if (name == "egl") return GlBackend::Egl;
  if (name == "osmesa") return GlBackend::Osmesa;
  if (name == "none") return GlBackend::None;
  return std::nullopt;
}

OffscreenGlContext::OffscreenGlContext(int width, int height, GlBackend backend) : impl_(std::make_unique<Impl>()) {
  impl_->width = width;
  impl_->height = height;
  std::string why;
  const bool tryEgl = backend == GlBackend::Any || backend == GlBackend::Egl;
  const bool tryOsmesa = backend == GlBackend::Any || backend == GlBackend::Osmesa;
  if (!tryEgl) why = "EGL: not tried (another backend was asked for)";
  if (tryEgl && impl_->makeEgl(&why))
    backend_ = "EGL";
  else if (tryOsmesa && impl_->makeOsmesa(&why))
    backend_ = "OSMesa";
  else
    throw Error("no offscreen OpenGL: " + why + " (install libegl-mesa0 libgl1-mesa-dri, or libosmesa6)");
}

OffscreenGlContext::~OffscreenGlContext() = default;

}  // namespace hormodular
