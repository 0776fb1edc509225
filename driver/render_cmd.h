// The commands that draw: `sdfc render` (a PNG or an animation of PNGs, with
// the headless GL runtime or, with --backend cpu, the CPU renderer), `sdfc
// probe` (the scene's distance at points, computed by the GPU shader) and
// `sdfc trace` (one pixel's march replayed on the CPU). Their registrations
// (commands.h) define their arguments; they throw driver::UsageError and
// driver::OutputError before any work, and return the exit status of
// main.cpp's header.
//
// render's settings: the defaults of render/settings.h, then a
// --quality preset other than reference, then the scene's blocks, then
// --quality reference, then the command line (--set render.NAME=V, --eye,
// --target, --up, --fov, --aa, --view); render/knobs.h says why.
// --quality reference renders with the CPU renderer in double: it picks
// --backend cpu when the backend is auto and refuses a GL backend. With no camera given by --eye, --target or the scene, the camera
// is framed automatically (render/framing.h) at the animation's first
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

#include <CLI/CLI.hpp>

#include "cpu.h"
#include "frame.h"
#include "renderer.h"
#include "driver.h"
#include "gl_context.h"
#include "image.h"
#include "knobs.h"
#include "shader_budget.h"

namespace sdf::driver {

void catch_signals();

// The command line's image and animation limits (docs/limits.md's table
// quotes them; tests/unit/readme_test.cpp holds it to them): each side of
// --size, the pixels of one image, and --frames.
using render::kMaxImageSide;  // the render layer's (frame.h)
using render::kMaxImagePixels;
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

// --view's help text, from the views' table (render/views.def):
// "shaded (the lit image), steps (...), ... or ray (...)".
std::string view_help();

// trace's text with each "at bytes B..E" spelled FILE:LINE:COL 'text'
// (trace_cmd.cpp; audit's too).
std::string located(const Compilation& c, const std::string& trace);

// ---- What render shares with the commands that draw many frames (tradeoff).

// --size WxH: two plain decimal numbers, each side 1..kMaxImageSide, at most
// kMaxImagePixels; else a usage error.
std::pair<int, int> parse_size(const std::string& s);
// A camera the march can use (eye and target apart, up usable); else a usage error.
void check_camera(const render::Camera& c);
// The camera flags as data (frame.h); a bad one is a usage error.
render::CameraChoice parse_camera_flags(const CameraArgs& a);
// --eye, --target, --up and --fov of render and trace.
void add_camera_flags(CLI::App* cmd, CameraArgs& c);
// The help of --set and --quality, render's and trace's.
extern const char* const kSetHelp;
extern const char* const kQualityHelp;
// The GL backends by name (render also takes "cpu"); else a usage error.
gl::Backend parse_backend(const std::string& name);
// A shader the GL driver rejects, in the scene's terms where the line table
// can tell: "0:LINE(COL): ..." names a line of map(), whose IR node has a
// span. scene is the one the shader was emitted from (a render's drawn one).
void report_driver_log(const Compilation& c, const Scene& scene, const GlslShader& shader, const std::string& log);
// A GL context, or nullptr after a message; verbose names the backend.
std::unique_ptr<gl::Context> open_gl(gl::Backend backend, bool verbose);

// A draw's failure said on stderr (a GL driver's log with the scene's
// expression behind its failing line); the exit status: kInputError for a
// shader over the budget, kInternal else.
int say_failure(const Compilation& c, const render::FramePlan& plan, const render::FrameFailure& f);
// The step report lines `sdfc render` prints as warnings without --verbose
// (step_bounds.h step_report_lines, located): every line when a part is left
// without a bound, else none.
std::vector<std::string> step_warnings(const Compilation& c, const render::StepReport& steps);
// The warnings `sdfc render` prints after a plan's first frame, without
// "sdfc: warning: ": on GL the llvmpipe loop budget, then the render
// report's (framing.h: the camera inside a solid, nothing seen, pixels out
// of steps, non-finite pixels), from the frame's stats view and shaded image
// drawn with the world settings s.
std::vector<std::string> frame_warnings(const render::FramePlan& plan, const render::RenderSettings& s,
                                        const Image& stats, const Image& shaded, bool gl);
// Prints a renderer's line as "sdfc: LINE".
void say_line(const std::string& line);

// The token a render's draws watch: the first signal sets it (catch_signals).
Cancel& render_cancel();
// The signal that asked a draw to stop, 0 when none did.
int cancel_signal();

}  // namespace sdf::driver
