// The commands that draw: `sdfc render` (a PNG or an animation of PNGs, with
// the headless GL runtime) and `sdfc probe` (the scene's distance at points,
// computed by the GPU shader). main.cpp defines their arguments and calls
// them; they throw driver::UsageError and driver::OutputError before any work,
// and return the exit status of main.cpp's header.
//
// Signals: catch_signals() installs the handlers for SIGINT, SIGTERM and
// SIGHUP. While a render draws its tiles, the first signal asks it to stop
// after the tile (the render then removes its temporary file and returns
// 128 + N); at any other time, or at a second signal, the handler removes the
// temporary files and exits 128 + N at once.
#pragma once
#include <string>
#include <vector>

#include "driver.h"
#include "shader_budget.h"

namespace sdf::driver {

void catch_signals();

struct RenderArgs {
  std::string scene, out, size = "1280x720", backend = "auto";
  double time = 0, fps = 30;
  int frames = 1;
  std::vector<std::string> sets;
  bool verbose = false;
  size_t shader_budget = kHardInlinedLines;
};

int cmd_render(const RenderArgs& args);

struct ProbeArgs {
  EvalArgs points;
  bool gradient = false, verbose = false;
  std::string backend = "auto";
  size_t shader_budget = kHardInlinedLines;
};

int cmd_probe(const ProbeArgs& args);

}  // namespace sdf::driver
