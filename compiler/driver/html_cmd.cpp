// sdfc html: the self-contained browser viewer (runtime/render/viewer.h). Placeholder: issue 13's viewer part fills it.
#include "commands.h"

namespace sdf::driver {

Command add_html_command(CLI::App& app) {
  (void)app;
  return {};
}

}  // namespace sdf::driver
