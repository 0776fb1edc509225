// Headless GL contexts behind one interface.
//
// Backends, tried in this order by Backend::Auto: an EGL hardware device
// (EGL_EXT_platform_device, as on NVIDIA machines), Mesa's EGL surfaceless
// platform (llvmpipe where there is no GPU), then OSMesa when it was found at
// build time (Mesa removed it in 25.1). The Null backend makes no context at
// all, for tests that need no pixels. A context is current on the thread that
// made it; GL entry points are loaded through the backend's GetProcAddress.
#pragma once
#include <GL/glcorearb.h>

#include <memory>
#include <string>

namespace sdf::gl {

enum class Backend { Auto, EglDevice, EglSurfaceless, OsMesa, Null };
const char* backend_name(Backend b);

// The GL 3.3 core entry points the runtime uses.
struct Api {
#define SDF_GL_FUNCTIONS(X)                                                                                           \
  X(PFNGLGETSTRINGPROC, GetString) X(PFNGLGETERRORPROC, GetError) X(PFNGLCREATESHADERPROC, CreateShader)             \
  X(PFNGLSHADERSOURCEPROC, ShaderSource) X(PFNGLCOMPILESHADERPROC, CompileShader)                                   \
  X(PFNGLGETSHADERIVPROC, GetShaderiv) X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                               \
  X(PFNGLDELETESHADERPROC, DeleteShader) X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                   \
  X(PFNGLATTACHSHADERPROC, AttachShader) X(PFNGLLINKPROGRAMPROC, LinkProgram)                                       \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv) X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                           \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram) X(PFNGLUSEPROGRAMPROC, UseProgram)                                       \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) X(PFNGLUNIFORM1FPROC, Uniform1f)                               \
  X(PFNGLUNIFORM2FPROC, Uniform2f) X(PFNGLUNIFORM3FPROC, Uniform3f) X(PFNGLUNIFORM4FPROC, Uniform4f)               \
  X(PFNGLUNIFORM1IPROC, Uniform1i) X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                     \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                   \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers) X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                         \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D) X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus) \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers) X(PFNGLGENTEXTURESPROC, GenTextures)                           \
  X(PFNGLBINDTEXTUREPROC, BindTexture) X(PFNGLTEXIMAGE2DPROC, TexImage2D) X(PFNGLTEXPARAMETERIPROC, TexParameteri)  \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures) X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                               \
  X(PFNGLVIEWPORTPROC, Viewport) X(PFNGLSCISSORPROC, Scissor) X(PFNGLENABLEPROC, Enable)                            \
  X(PFNGLDISABLEPROC, Disable) X(PFNGLDRAWARRAYSPROC, DrawArrays) X(PFNGLREADPIXELSPROC, ReadPixels)                \
  X(PFNGLFINISHPROC, Finish) X(PFNGLPIXELSTOREIPROC, PixelStorei)
#define SDF_GL_MEMBER(type, name) type name = nullptr;
  SDF_GL_FUNCTIONS(SDF_GL_MEMBER)
#undef SDF_GL_MEMBER
};

class Context {
 public:
  virtual ~Context() = default;
  Backend backend() const { return backend_; }
  const Api& api() const { return api_; }
  // "EGL surfaceless: llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6"
  std::string describe() const;
  // Makes this context current on the calling thread again (after another
  // context was made current there).
  virtual bool make_current() { return true; }

 protected:
  using Loader = void* (*)(const char*);
  bool load(Loader loader, std::string& why);
  Backend backend_ = Backend::Null;
  Api api_;
};

// Makes a context with the backend asked for (Auto: the first that works).
// On failure returns null and says why, backend by backend.
std::unique_ptr<Context> make_context(Backend backend, std::string& why);

}  // namespace sdf::gl
