#include "gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <vector>

#if defined(SDFC_HAVE_OSMESA)
#include <GL/osmesa.h>
#include <dlfcn.h>
#endif

namespace sdf::gl {

const char* backend_name(Backend b) {
  switch (b) {
    case Backend::Auto: return "auto";
    case Backend::EglDevice: return "EGL device";
    case Backend::EglSurfaceless: return "EGL surfaceless";
    case Backend::OsMesa: return "OSMesa";
    case Backend::Null: return "null";
  }
  return "?";
}

bool Context::load(Loader loader, std::string& why) {
#define SDF_GL_LOAD(type, name)                                                   \
  api_.name = reinterpret_cast<type>(loader("gl" #name));                         \
  if (!api_.name) {                                                               \
    why = "the GL entry point gl" #name " is missing";                            \
    return false;                                                                 \
  }
  SDF_GL_FUNCTIONS(SDF_GL_LOAD)
#undef SDF_GL_LOAD
  return true;
}

std::string Context::describe() const {
  std::string out = backend_name(backend_);
  if (!api_.GetString) return out;
  auto str = [&](GLenum e) {
    const GLubyte* s = api_.GetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return out + ": " + str(GL_RENDERER) + ", " + str(GL_VERSION);
}

namespace {

class NullContext final : public Context {
 public:
  NullContext() { backend_ = Backend::Null; }
};

void* egl_proc(const char* name) { return reinterpret_cast<void*>(eglGetProcAddress(name)); }

class EglContext final : public Context {
 public:
  ~EglContext() override {
    if (display_ == EGL_NO_DISPLAY) return;
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    // No eglTerminate: a platform display is one per process, shared by every
    // context made on it, and terminating it would take the others down.
  }

  bool make_current() override { return eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_); }

  // A GL 3.3 core context with no surface, current on this thread.
  bool init(Backend b, EGLDisplay display, std::string& why) {
    backend_ = b;
    display_ = display;
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, nullptr, nullptr)) {
      why = "no EGL display";
      display_ = EGL_NO_DISPLAY;
      return false;
    }
    const char* ext = eglQueryString(display_, EGL_EXTENSIONS);
    if (!ext || !std::strstr(ext, "EGL_KHR_no_config_context") || !std::strstr(ext, "EGL_KHR_surfaceless_context")) {
      why = "the EGL display cannot make a context without a surface";
      return false;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      why = "EGL has no desktop OpenGL";
      return false;
    }
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (context_ == EGL_NO_CONTEXT || !eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      why = "no OpenGL 3.3 core context";
      return false;
    }
    return load(egl_proc, why);
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

// The first EGL device that is not Mesa's software device.
EGLDisplay hardware_device_display(std::string& why) {
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!query_devices || !query_string || !platform_display) {
    why = "no EGL_EXT_device_enumeration";
    return EGL_NO_DISPLAY;
  }
  EGLint n = 0;
  if (!query_devices(0, nullptr, &n) || n <= 0) {
    why = "no EGL devices";
    return EGL_NO_DISPLAY;
  }
  std::vector<EGLDeviceEXT> devices(static_cast<size_t>(n));
  query_devices(n, devices.data(), &n);
  for (EGLDeviceEXT d : devices) {
    const char* ext = query_string(d, EGL_EXTENSIONS);
    if (ext && std::strstr(ext, "EGL_MESA_device_software")) continue;
    return platform_display(EGL_PLATFORM_DEVICE_EXT, d, nullptr);
  }
  why = "only software EGL devices";
  return EGL_NO_DISPLAY;
}

EGLDisplay surfaceless_display(std::string& why) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!client || !std::strstr(client, "EGL_MESA_platform_surfaceless") || !platform_display) {
    why = "no EGL_MESA_platform_surfaceless";
    return EGL_NO_DISPLAY;
  }
  return platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
}

#if defined(SDFC_HAVE_OSMESA)
// OSMesa is opened at run time, and only when it is tried: linking it would
// load all of LLVM into every sdfc process at start-up (tens of ms).
struct OsMesaLib {
  decltype(&OSMesaCreateContextAttribs) create = nullptr;
  decltype(&OSMesaMakeCurrent) make_current = nullptr;
  decltype(&OSMesaDestroyContext) destroy = nullptr;
  decltype(&OSMesaGetProcAddress) proc = nullptr;

  static const OsMesaLib* get() {
    static OsMesaLib lib;
    static bool tried = false;
    if (!tried) {
      tried = true;
      void* h = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
      if (!h) h = dlopen("libOSMesa.so", RTLD_NOW | RTLD_LOCAL);
      if (h) {
        lib.create = reinterpret_cast<decltype(lib.create)>(dlsym(h, "OSMesaCreateContextAttribs"));
        lib.make_current = reinterpret_cast<decltype(lib.make_current)>(dlsym(h, "OSMesaMakeCurrent"));
        lib.destroy = reinterpret_cast<decltype(lib.destroy)>(dlsym(h, "OSMesaDestroyContext"));
        lib.proc = reinterpret_cast<decltype(lib.proc)>(dlsym(h, "OSMesaGetProcAddress"));
      }
    }
    return lib.create && lib.make_current && lib.destroy && lib.proc ? &lib : nullptr;
  }
};

void* osmesa_proc(const char* name) { return reinterpret_cast<void*>(OsMesaLib::get()->proc(name)); }

class OsMesaContext final : public Context {
 public:
  ~OsMesaContext() override {
    if (context_) OsMesaLib::get()->destroy(context_);
  }
  bool make_current() override {
    return OsMesaLib::get()->make_current(context_, pixel_, GL_UNSIGNED_BYTE, 1, 1);
  }
  bool init(std::string& why) {
    backend_ = Backend::OsMesa;
    const OsMesaLib* lib = OsMesaLib::get();
    if (!lib) {
      why = "libOSMesa.so.8 cannot be loaded";
      return false;
    }
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context_ = lib->create(attribs, nullptr);
    // OSMesa wants a buffer to be current; rendering goes to framebuffer objects.
    if (!context_ || !lib->make_current(context_, pixel_, GL_UNSIGNED_BYTE, 1, 1)) {
      why = "no OSMesa 3.3 core context";
      return false;
    }
    return load(osmesa_proc, why);
  }

 private:
  OSMesaContext context_ = nullptr;
  unsigned char pixel_[4] = {};
};
#endif

std::unique_ptr<Context> try_backend(Backend b, std::string& why) {
  switch (b) {
    case Backend::Null: return std::make_unique<NullContext>();
    case Backend::EglDevice:
    case Backend::EglSurfaceless: {
      auto c = std::make_unique<EglContext>();
      EGLDisplay d = b == Backend::EglDevice ? hardware_device_display(why) : surfaceless_display(why);
      if (d != EGL_NO_DISPLAY && c->init(b, d, why)) return c;
      return nullptr;
    }
    case Backend::OsMesa: {
#if defined(SDFC_HAVE_OSMESA)
      auto c = std::make_unique<OsMesaContext>();
      if (c->init(why)) return c;
#else
      why = "sdfc was built without OSMesa";
#endif
      return nullptr;
    }
    case Backend::Auto: break;
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<Context> make_context(Backend backend, std::string& why) {
  if (backend != Backend::Auto) {
    std::string reason;
    auto c = try_backend(backend, reason);
    if (!c) why = std::string(backend_name(backend)) + ": " + reason;
    return c;
  }
  why.clear();
  for (Backend b : {Backend::EglDevice, Backend::EglSurfaceless, Backend::OsMesa}) {
    std::string reason;
    if (auto c = try_backend(b, reason)) return c;
    why += std::string(why.empty() ? "" : "; ") + backend_name(b) + ": " + reason;
  }
  return nullptr;
}

}  // namespace sdf::gl
