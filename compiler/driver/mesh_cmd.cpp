// sdfc mesh: a triangle mesh of the scene's surface (compiler/mesh.h). Placeholder: issue 13's mesh part fills it.
#include "commands.h"

namespace sdf::driver {

Command add_mesh_command(CLI::App& app) {
  (void)app;
  return {};
}

}  // namespace sdf::driver
