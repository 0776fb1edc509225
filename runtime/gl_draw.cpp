#include "gl_draw.h"

#include <algorithm>

#include "gl_templates.h"  // generated from runtime/*.glsl at configure time

namespace sdf::gl {
namespace {

GLuint compile(const Api& gl, GLenum stage, const std::string& src, std::string& log) {
  GLuint s = gl.CreateShader(stage);
  const char* text = src.c_str();
  gl.ShaderSource(s, 1, &text, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[8192];
    GLsizei n = 0;
    gl.GetShaderInfoLog(s, sizeof buf, &n, buf);
    log += std::string(stage == GL_VERTEX_SHADER ? "vertex shader: " : "fragment shader: ") + std::string(buf, static_cast<size_t>(n));
    gl.DeleteShader(s);
    return 0;
  }
  return s;
}

}  // namespace

// A linked program, deleted with its shaders on scope exit.
class Program {
 public:
  Program(const Api& gl, const std::string& vert, const std::string& frag, std::string& log) : gl_(gl) {
    GLuint vs = compile(gl, GL_VERTEX_SHADER, vert, log);
    GLuint fs = vs ? compile(gl, GL_FRAGMENT_SHADER, frag, log) : 0;
    if (!fs) {
      if (vs) gl.DeleteShader(vs);
      return;
    }
    id_ = gl.CreateProgram();
    gl.AttachShader(id_, vs);
    gl.AttachShader(id_, fs);
    gl.LinkProgram(id_);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(id_, GL_LINK_STATUS, &ok);
    if (!ok) {
      char buf[8192];
      GLsizei n = 0;
      gl.GetProgramInfoLog(id_, sizeof buf, &n, buf);
      log += "link: " + std::string(buf, static_cast<size_t>(n));
      gl.DeleteProgram(id_);
      id_ = 0;
    }
  }
  ~Program() {
    if (!tables_.empty()) gl_.DeleteTextures(static_cast<GLsizei>(tables_.size()), tables_.data());
    if (id_) gl_.DeleteProgram(id_);
  }
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  explicit operator bool() const { return id_ != 0; }

  // Resolution and Points from the interface, the rest from the host.
  void use(const ShaderInterface& interface, const std::vector<UniformValue>& values, int width, int height) const {
    gl_.UseProgram(id_);
    for (const UniformDecl& u : interface.uniforms) {
      if (u.source == UniformSource::Resolution)
        set({.name = u.name, .size = 3, .v = {static_cast<float>(width), static_cast<float>(height), 1.0f}});
      if (u.source == UniformSource::Points) set({.name = u.name, .integer = true, .v = {0}});
      if (u.source == UniformSource::Table) bind_table(interface, u);
    }
    for (const UniformValue& v : values) set(v);
    gl_.ActiveTexture(GL_TEXTURE0);
  }

 private:
  // Table k on texture unit 1 + k, uploaded at its first use (a program is
  // drawn with the interface it was made from).
  void bind_table(const ShaderInterface& interface, const UniformDecl& u) const {
    if (u.index >= interface.tables.size()) return;
    if (tables_.size() <= u.index) tables_.resize(u.index + 1, 0);
    const ShaderTable& t = interface.tables[u.index];
    gl_.ActiveTexture(GL_TEXTURE1 + u.index);
    if (!tables_[u.index]) {
      gl_.GenTextures(1, &tables_[u.index]);
      gl_.BindTexture(GL_TEXTURE_2D, tables_[u.index]);
      gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, t.width, t.height, 0, GL_RGBA, GL_FLOAT, t.rgba.data());
      gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    gl_.BindTexture(GL_TEXTURE_2D, tables_[u.index]);
    set({.name = u.name, .integer = true, .v = {static_cast<float>(1 + u.index)}});
  }
  void set(const UniformValue& u) const {
    GLint loc = gl_.GetUniformLocation(id_, u.name.c_str());
    if (loc < 0) return;  // declared but optimised away
    if (u.integer) {
      gl_.Uniform1i(loc, static_cast<GLint>(u.v[0]));
      return;
    }
    switch (u.size) {
      case 1: gl_.Uniform1f(loc, u.v[0]); break;
      case 2: gl_.Uniform2f(loc, u.v[0], u.v[1]); break;
      case 3: gl_.Uniform3f(loc, u.v[0], u.v[1], u.v[2]); break;
      default: gl_.Uniform4f(loc, u.v[0], u.v[1], u.v[2], u.v[3]); break;
    }
  }
  const Api& gl_;
  GLuint id_ = 0;
  mutable std::vector<GLuint> tables_;  // by table index, 0 until uploaded
};

namespace {

// A framebuffer object with one texture attached, bound while it lives, and
// the vertex array object a core profile needs to draw.
class Target {
 public:
  Target(const Api& gl, int width, int height, GLint internal, GLenum format, GLenum type) : gl_(gl) {
    gl.GenTextures(1, &tex_);
    gl.BindTexture(GL_TEXTURE_2D, tex_);
    gl.TexImage2D(GL_TEXTURE_2D, 0, internal, width, height, 0, format, type, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.GenFramebuffers(1, &fbo_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex_, 0);
    ok_ = gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    gl.GenVertexArrays(1, &vao_);
    gl.BindVertexArray(vao_);
    gl.Viewport(0, 0, width, height);
  }
  ~Target() {
    gl_.BindVertexArray(0);
    gl_.DeleteVertexArrays(1, &vao_);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.DeleteFramebuffers(1, &fbo_);
    gl_.DeleteTextures(1, &tex_);
  }
  Target(const Target&) = delete;
  Target& operator=(const Target&) = delete;
  bool ok() const { return ok_; }

 private:
  const Api& gl_;
  GLuint tex_ = 0, fbo_ = 0, vao_ = 0;
  bool ok_ = false;
};

// One draw per tile of the rectangle, each finished before the next; false
// when cancel asked to stop after a tile.
bool draw_tiles(const Api& gl, int width, int height, int tile, Cancel* cancel = nullptr) {
  if (cancel) cancel->armed.store(1);
  bool stopped = false;
  gl.Enable(GL_SCISSOR_TEST);
  for (int y = 0; y < height && !stopped; y += tile)
    for (int x = 0; x < width && !stopped; x += tile) {
      gl.Scissor(x, y, std::min(tile, width - x), std::min(tile, height - y));
      gl.DrawArrays(GL_TRIANGLES, 0, 3);
      gl.Finish();
      stopped = cancel && cancel->requested.load() != 0;
    }
  gl.Disable(GL_SCISSOR_TEST);
  if (cancel) cancel->armed.store(0);
  return !stopped;
}

}  // namespace

Drawer::Drawer(const Context& ctx, const std::string& vertex, const std::string& fragment, std::string& log)
    : ctx_(ctx) {
  if (!ctx.api().CreateShader) {
    log = "the null backend draws nothing";
    return;
  }
  auto prog = std::make_unique<Program>(ctx.api(), vertex, fragment, log);
  if (*prog) program_ = std::move(prog);
}

Drawer::~Drawer() = default;

std::optional<Image> Drawer::render(const ShaderInterface& interface, const std::vector<UniformValue>& values,
                                    const RenderOptions& o, std::string& log) const {
  if (!program_) {
    log = "the program did not compile";
    return std::nullopt;
  }
  const Api& gl = ctx_.api();
  Target target(gl, o.width, o.height, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE);
  if (!target.ok()) {
    log = "the framebuffer object is incomplete";
    return std::nullopt;
  }
  program_->use(interface, values, o.width, o.height);
  if (!draw_tiles(gl, o.width, o.height, std::max(16, o.tile), o.cancel)) {
    log = "cancelled";
    return std::nullopt;
  }
  Image img{o.width, o.height, std::vector<uint8_t>(static_cast<size_t>(o.width) * static_cast<size_t>(o.height) * 4)};
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, o.width, o.height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
  // GL's rows go bottom up; images go top down.
  size_t row = static_cast<size_t>(o.width) * 4;
  for (int y = 0; y < o.height / 2; ++y)
    std::swap_ranges(img.rgba.begin() + static_cast<long>(row * static_cast<size_t>(y)),
                     img.rgba.begin() + static_cast<long>(row * static_cast<size_t>(y + 1)),
                     img.rgba.begin() + static_cast<long>(row * static_cast<size_t>(o.height - 1 - y)));
  return img;
}

std::optional<Image> render(const Context& ctx, const std::string& vertex, const FragmentShader& fragment,
                            const RenderOptions& o, std::string& log) {
  Drawer drawer(ctx, vertex, fragment.source, log);
  if (!drawer.ok()) return std::nullopt;
  return drawer.render(fragment.interface, fragment.values, o, log);
}

ShaderMain probe_main(bool gradient, double eps) {
  ShaderMain m{.name = "probe",
               .uniforms = {{.name = "uPoints", .type = "sampler2D", .source = UniformSource::Points}},
               .text = gl_templates::kProbe,
               .map_calls = gradient ? 7u : 1u};
  if (gradient) m.defines = {"SDF_GRADIENT", "SDF_EPS " + glsl_float(eps)};
  return m;
}

std::optional<std::vector<float>> Drawer::probe(const ShaderInterface& interface, const std::vector<UniformValue>& values,
                                                const std::vector<float>& xyz, int channels, std::string& log) const {
  if (!program_) {
    log = "the program did not compile";
    return std::nullopt;
  }
  const Api& gl = ctx_.api();
  size_t n = xyz.size() / 3;
  std::vector<float> out(n * static_cast<size_t>(channels));
  constexpr size_t kWidth = 1024, kChunk = kWidth * 1024;  // points per draw
  for (size_t start = 0; start < n; start += kChunk) {
    size_t m = std::min(kChunk, n - start);
    int w = static_cast<int>(std::min(m, kWidth));
    int h = static_cast<int>((m + kWidth - 1) / kWidth);
    std::vector<float> texels(static_cast<size_t>(w) * static_cast<size_t>(h) * 3, 0.0f);
    std::copy(xyz.begin() + static_cast<long>(start * 3), xyz.begin() + static_cast<long>((start + m) * 3), texels.begin());
    GLuint points = 0;
    gl.ActiveTexture(GL_TEXTURE0);
    gl.GenTextures(1, &points);
    gl.BindTexture(GL_TEXTURE_2D, points);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, w, h, 0, GL_RGB, GL_FLOAT, texels.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    {
      Target target(gl, w, h, channels == 1 ? GL_R32F : GL_RGBA32F, channels == 1 ? GL_RED : GL_RGBA, GL_FLOAT);
      if (!target.ok()) {
        log = "the float framebuffer object is incomplete";
        gl.DeleteTextures(1, &points);
        return std::nullopt;
      }
      gl.ActiveTexture(GL_TEXTURE0);
      gl.BindTexture(GL_TEXTURE_2D, points);
      program_->use(interface, values, w, h);
      draw_tiles(gl, w, h, 256);
      std::vector<float> result(static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(channels));
      gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
      gl.ReadPixels(0, 0, w, h, channels == 1 ? GL_RED : GL_RGBA, GL_FLOAT, result.data());
      std::copy(result.begin(), result.begin() + static_cast<long>(m * static_cast<size_t>(channels)),
                out.begin() + static_cast<long>(start * static_cast<size_t>(channels)));
    }
    gl.DeleteTextures(1, &points);
  }
  return out;
}

std::optional<std::vector<float>> probe(const Context& ctx, const std::string& vertex, const FragmentShader& fragment,
                                        const std::vector<float>& xyz, int channels, std::string& log) {
  if (!ctx.api().CreateShader) {
    log = "the null backend computes nothing";
    return std::nullopt;
  }
  Drawer drawer(ctx, vertex, fragment.source, log);
  if (!drawer.ok()) return std::nullopt;
  return drawer.probe(fragment.interface, fragment.values, xyz, channels, log);
}

}  // namespace sdf::gl
