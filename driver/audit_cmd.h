// sdfc audit and sdfc dump --stage lipschitz: the derived step bounds of a
// scene (compiler/lipschitz.h) and their check by sampling (render/audit.h).
#pragma once
#include <string>
#include <vector>

namespace sdf::driver {

struct AuditArgs {
  std::string scene;
  double time = 0;
  std::vector<std::string> sets;
  size_t samples = 20000;
  double half = 0;  // 0: not given; else (> 0, as --half checks) the cube [-half, half]^3 instead of the scene's bounds
};

// Exit 0 when every sample and the hunted quotient are within the derived
// bound and the scene's render.lipschitz (when it sets one); 70 (a bug in the
// bounds, as main.cpp reserves it) when one exceeds the derived bound; else 1
// when the hunted quotient exceeds render.lipschitz, after error E0560 at
// the setting on standard error: a scene whose hand-set bound is unsound
// fails a script's check, as a scene with an error does.
int cmd_audit(const AuditArgs& args);

// Every node's bound and class over the audit's box, then the distance's
// parts as a render bounds them on their own (step_bounds.h).
int cmd_dump_lipschitz(const std::string& path, double half);
// `sdfc dump --stage bounds`: the instanced groups, their templates, member
// boxes and grids (instancing.h).
int cmd_dump_bounds(const std::string& path);

}  // namespace sdf::driver
