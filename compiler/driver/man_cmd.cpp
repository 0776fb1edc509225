// sdfc man: the man page, generated from the app's option tables. Placeholder: issue 13's install part fills it.
#include "commands.h"

namespace sdf::driver {

Command add_man_command(CLI::App& app) {
  (void)app;
  return {};
}

}  // namespace sdf::driver
