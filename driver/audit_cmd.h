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

// Exit 0 when every sample is within the derived bound, 70 (a bug in the
// bounds, as main.cpp reserves it) when one is not.
int cmd_audit(const AuditArgs& args);

// Every node's bound and class over the audit's box, then the distance's
// parts as a render bounds them on their own (step_bounds.h).
int cmd_dump_lipschitz(const std::string& path, double half);
// `sdfc dump --stage bounds`: the instanced groups, their templates, member
// boxes and grids (instancing.h).
int cmd_dump_bounds(const std::string& path);

}  // namespace sdf::driver
