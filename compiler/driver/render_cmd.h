// The commands that draw: `sdfc render` (a PNG or an animation of PNGs, with
// the headless GL runtime or, with --backend cpu, the CPU renderer), `sdfc
// probe` (the scene's distance at points, computed by the GPU shader) and
// `sdfc trace` (one pixel's march replayed on the CPU). main.cpp defines
// their arguments and calls them; they throw driver::UsageError and
// driver::OutputError before any work, and return the exit status of
// main.cpp's header.
//
// render's settings: the defaults of runtime/render/settings.h, then a
// --quality preset other than reference, then the scene's blocks, then
// --quality reference, then the command line (--set render.NAME=V, --eye,
// --target, --up, --fov, --aa, --view); runtime/render/knobs.h says why.
// --quality reference renders with the CPU renderer in double: it picks
// --backend cpu when the backend is auto and refuses a GL backend. With no camera given by --eye, --target or the scene, the camera
// is framed automatically (runtime/render/framing.h) at the animation's first
// frame (the same camera on every shard); --up and --fov alone are used by the
// framing. The render report (framing.h) goes to stderr: in full with
// --verbose, its warnings always. Animations print a progress line (redrawn
// in place on a terminal, one line per frame otherwise); --shard I/N renders
// the frames f with f % N == I, keeping the global frame numbers and names.
//
// Signals: catch_signals() installs the handlers for SIGINT, SIGTERM and
// SIGHUP. While a render draws its tiles, the first signal asks it to stop
// after the tile (the render then removes its temporary file and returns
// 128 + N); at any other time, or at a second signal, the handler removes the
// temporary files and exits 128 + N at once.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cpu.h"
#include "driver.h"
#include "gl_context.h"
#include "image.h"
#include "knobs.h"
#include "shader_budget.h"

namespace sdf::driver {

void catch_signals();

// The command line's image and animation limits (README.md's limits table
// quotes them; tests/unit/readme_test.cpp holds it to them): each side of
// --size, the pixels of one image, and --frames.
inline constexpr long kMaxImageSide = 16384;
inline constexpr long kMaxImagePixels = 64l << 20;
inline constexpr int kMaxFrames = 100000;

// The camera flags, as written; empty when not given.
struct CameraArgs {
  std::string eye, target, up, fov;
};

// Splits --set of render and trace: render.NAME=V goes to the knobs
// (checked: an unknown knob or a value out of range is a UsageError), the
// rest to param_sets; --quality NAME is the preset.
render::KnobChoice parse_knob_args(const std::string& quality, const std::vector<std::string>& sets,
                                   std::vector<std::string>& param_sets);

struct RenderArgs {
  std::string scene, out, size = "1280x720", backend = "auto", quality;
  double time = 0, fps = 30;
  int frames = 1;
  std::vector<std::string> sets;
  bool verbose = false;
  size_t shader_budget = kHardInlinedLines;
  CameraArgs camera;
  std::optional<int> aa;  // not given: the scene's render { aa }, else 1
  std::string view = "shaded", shard;
  std::string precision = "float";  // double: the CPU renderer in double (--backend cpu only)
};

int cmd_render(const RenderArgs& args);

// --view's help text, from the views' table (runtime/render/views.def):
// "shaded (the lit image), steps (...), ... or ray (...)".
std::string view_help();

struct TraceArgs {
  std::string scene, pixel, size = "1280x720", quality;
  double time = 0;
  std::vector<std::string> sets;
  CameraArgs camera;
};

int cmd_trace(const TraceArgs& args);

// trace's text with each "at bytes B..E" spelled FILE:LINE:COL 'text'.
std::string located(const Compilation& c, const std::string& trace);

struct ProbeArgs {
  EvalArgs points;
  bool gradient = false, verbose = false;
  std::string backend = "auto";
  size_t shader_budget = kHardInlinedLines;
};

int cmd_probe(const ProbeArgs& args);

// ---- What render shares with the commands that draw many frames (tradeoff).

// --size WxH: two plain decimal numbers, each side 1..kMaxImageSide, at most
// kMaxImagePixels; else a usage error.
std::pair<int, int> parse_size(const std::string& s);
// A camera the march can use (eye and target apart, up usable); else a usage error.
void check_camera(const render::Camera& c);
// A GL context, or nullptr after a message; verbose names the backend.
std::unique_ptr<gl::Context> open_gl(gl::Backend backend, bool verbose);

// One backend drawing frames of a camera-relative scene (relative.h) about
// origin at w x h; draw() takes the settings in world coordinates.
class FrameDrawer {
 public:
  virtual ~FrameDrawer() = default;
  // The image of one frame; nullopt when cancelled (cancel_signal()) or
  // after a failure, with its message printed and rc set.
  virtual std::optional<Image> draw(const render::RenderSettings& settings, const FrameInputs& in, int& rc) = 0;
  virtual bool has_stats_view(const render::RenderSettings& settings) const = 0;
};

// The GL drawer, its shader for first checked (budget, glslang); nullptr
// with rc after a message. c, relative and ctx must outlive it.
std::unique_ptr<FrameDrawer> gl_drawer(const Compilation& c, const Scene& relative, const render::Vec3& origin,
                                       const std::string& name, int w, int h, const render::RenderSettings& first,
                                       size_t budget, const gl::Context& ctx, int& rc);
// The CPU drawer; counters, when given, hold the last draw's.
std::unique_ptr<FrameDrawer> cpu_drawer(const Scene& relative, const render::Vec3& origin, int w, int h,
                                        render::CpuCounters* counters = nullptr);
// The signal that asked a draw to stop, 0 when none did.
int cancel_signal();

}  // namespace sdf::driver
