// The renderer: a frame's plan (frame.h) -> its images, on one of two
// backends behind one interface. The GL backend checks each shader before
// any GL work (the shader budget, then glslang), keeps one program per kind
// of draw (keyed by the main's text and defines: the image's, the stats
// view's) and sets the host's uniforms; the CPU backend runs the same march
// in C++ (cpu.h), every view included. Both draw the plan's drawn scene
// about its origin and take each frame's settings in world coordinates.
//
// A renderer prints nothing: what a caller shows goes to options.say (one
// line each, without "sdfc: "), and a failure is data (failure()).
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>

#include "cpu.h"
#include "frame.h"
#include "gl_context.h"
#include "gl_draw.h"
#include "image.h"
#include "shader_budget.h"

namespace sdf::render {

struct RendererOptions {
  std::string scene_name = "scene";  // for the shader's header comment
  // GL: refuse a shader over this many inlined lines (shader_budget.h);
  // 0 checks nothing.
  size_t shader_budget = kHardInlinedLines;
  Cancel* cancel = nullptr;  // none: every draw runs to its end
  int tile = 256;            // GL: rows of tiles, so a cancel stops soon
  // With verbose, say() also gets what each shader became (instancing
  // notes), each program linked (GL) and the pruning (CPU).
  bool verbose = false;
  std::function<void(const std::string&)> say = nullptr;
  CpuCounters* counters = nullptr;  // CPU: when given, the last draw's
  // CPU: the rest of cpu.h's CpuOptions (threads, pruning, the ray readout).
  int threads = 0;
  bool prune = true;
  size_t prune_from = kPruneFromTape;
  std::vector<RayPixel>* rays = nullptr;
};

// Why a draw gave no image.
struct FrameFailure {
  enum class Kind { None, Cancelled, OverBudget, Rejected } kind = Kind::None;
  // "error: ..." or "internal compiler error: ...", without "sdfc: ".
  std::string message = {};
  // Rejected by the GL driver: its log and the shader, so a caller can name
  // the scene's expression behind the failing line (span_of_driver_log).
  std::string driver_log = {};
  const GlslShader* shader = nullptr;
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  // The image of one frame at these world settings (plan.settings()), or
  // nullopt with failure() set.
  virtual std::optional<Image> draw(const RenderSettings& world, const FrameInputs& in) = 0;
  // The stats view of the same frame (one sample a pixel), for the report.
  std::optional<RenderStats> stats(const RenderSettings& world, const FrameInputs& in);
  // The same frame in another view at one sample a pixel.
  std::optional<Image> draw_view(const RenderSettings& world, View view, const FrameInputs& in);
  const FrameFailure& failure() const { return failure_; }
  virtual const char* backend() const = 0;  // "gl", "cpu"

 protected:
  void fail(FrameFailure::Kind kind, std::string message = {});
  FrameFailure failure_;
};

class GlRenderer : public Renderer {
 public:
  // The plan must outlive the renderer.
  GlRenderer(const FramePlan& plan, RendererOptions options = {});
  // Emits and checks the shader of these world settings before any GL work;
  // false with failure() set.
  bool prepare(const RenderSettings& world);
  // The context every later draw uses; it must outlive this renderer.
  void attach(const gl::Context& ctx) { ctx_ = &ctx; }
  std::optional<Image> draw(const RenderSettings& world, const FrameInputs& in) override;
  const char* backend() const override { return "gl"; }

 private:
  struct Program {
    std::string view;  // the view it draws, for the verbose line
    FrameShader shader;
    std::unique_ptr<gl::Drawer> drawer;  // linked at the first draw
    FrameFailure failure;
  };
  Program& program(const RenderSettings& drawn, size_t budget);
  const InstancePlan& instancing(uint32_t budget);
  void check(Program& p, size_t budget) const;
  void link(Program& p);
  void say(const std::string& line) const;

  const FramePlan& plan_;
  RendererOptions o_;
  const gl::Context* ctx_ = nullptr;
  std::string vertex_;
  std::unordered_map<std::string, Program> programs_;
  std::map<uint32_t, InstancePlan> instancing_;
  size_t linked_ = 0;
};

class CpuRenderer : public Renderer {
 public:
  CpuRenderer(const FramePlan& plan, RendererOptions options = {}) : plan_(plan), o_(std::move(options)) {}
  std::optional<Image> draw(const RenderSettings& world, const FrameInputs& in) override;
  const char* backend() const override { return "cpu"; }
  // "pruning skipped 97.1% of the distance's instructions (412 cells, tapes
  // of 9-1,800 of 60,001 instructions)", or why it did not prune.
  static std::string pruning_line(const CpuCounters& k);

 private:
  const FramePlan& plan_;
  RendererOptions o_;
};

}  // namespace sdf::render
