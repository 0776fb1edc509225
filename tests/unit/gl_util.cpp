// The shared GL helpers of the tests (gl_util.h).
#include "gl_util.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "gl_draw.h"
#include "glsl.h"
#include "host_uniforms.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {

gl::Context* context() {
  static std::string why;
  static std::unique_ptr<gl::Context> ctx = gl::make_context(gl::Backend::Auto, why);
  if (ctx) {
    ctx->make_current();  // other test files make contexts of their own (framing_test)
    static bool said = false;
    if (!said) std::printf("[ GL ] %s\n", ctx->describe().c_str());
    said = true;
  }
  return ctx.get();
}

std::vector<float> gpu_distances(const Scene& s, const std::vector<float>& xyz) {
  std::string log;
  GlslShader frag = probe_shader(s);
  std::vector<UniformValue> values = default_uniforms(s, frag);
  auto d = gl::probe(*context(), emit_vertex(), {frag.source, frag.interface, values}, xyz, 1, log);
  EXPECT_TRUE(d) << log;
  return d ? *d : std::vector<float>();
}

std::vector<float> cpu_distances(const Scene& s, const std::vector<float>& xyz) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ev(tape);
  ev.set_params(s.param_defaults());
  size_t n = xyz.size() / 3;
  std::vector<float> x(n), y(n), z(n), out(n);
  for (size_t i = 0; i < n; ++i) x[i] = xyz[3 * i], y[i] = xyz[3 * i + 1], z[i] = xyz[3 * i + 2];
  ev.eval(x.data(), y.data(), z.data(), n, out.data());
  return out;
}

}  // namespace sdf::test
