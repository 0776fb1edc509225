// sdfc knobs: every render knob (render/knobs.h) with its range,
// default and each --quality preset's value.
#include <cstdio>

#include "commands.h"
#include "driver.h"
#include "knobs.h"

namespace sdf::driver {

Command add_knobs_command(CLI::App& app) {
  return {app.add_subcommand("knobs", "List every render knob: its range, default and each --quality preset's value"),
          [] { return std::fputs(render::knob_table().c_str(), stdout) < 0 ? kInputError : kOk; }};
}

}  // namespace sdf::driver
