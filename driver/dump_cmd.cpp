// sdfc dump: a stage of the compilation as text, one node or instruction a
// line: the AST, the IR, the ranges, the tape, and (audit_cmd.cpp) the
// Lipschitz bounds and the instanced groups' bounds.
#include <cstdio>
#include <memory>
#include <string>

#include "audit_cmd.h"
#include "commands.h"
#include "driver.h"
#include "ir_dump.h"
#include "tape.h"

namespace sdf::driver {
namespace {

struct DumpArgs {
  std::string path, stage = "ir";
  double half = 0;
};

// The AST of a scene with errors is still printed when it parsed (exit 1).
int cmd_dump(const DumpArgs& a) {
  if (a.stage == "lipschitz") return cmd_dump_lipschitz(a.path, a.half);
  if (a.stage == "bounds") return cmd_dump_bounds(a.path);
  auto c = load(a.path, a.stage != "ast");
  if (!c) return kInputError;
  if (a.stage == "ast") {
    std::fputs(ast::dump(c->program, *c->source).c_str(), stdout);
    return c->diags.has_errors() ? kInputError : kOk;
  }
  const Scene& s = *c->scene;
  if (a.stage == "ir") std::fputs(dump_ir(s).c_str(), stdout);
  else if (a.stage == "ranges") std::fputs(dump_ranges(s).c_str(), stdout);
  else std::fputs(dump_tape(make_tape(s.ir, s.distance()), s.param_names()).c_str(), stdout);
  return kOk;
}

}  // namespace

Command add_dump_command(CLI::App& app) {
  auto a = std::make_shared<DumpArgs>();
  auto* dump = app.add_subcommand("dump", "Print a stage of the compilation as text");
  dump->add_option("--stage", a->stage, "ast, ir, ranges, lipschitz, bounds or tape")
      ->check(CLI::IsMember({"ast", "ir", "ranges", "lipschitz", "bounds", "tape"}))
      ->capture_default_str();
  dump->add_option("--half", a->half, "lipschitz: bounds over the cube [-H, H]^3 (default: the scene's finite part, widened by a quarter)")
      ->transform(number_flag(true));
  dump->add_option("SCENE", a->path, "the .sdf file ('-' for standard input)")->required();
  add_import_flag(dump);
  return {dump, [a] { return cmd_dump(*a); }};
}

}  // namespace sdf::driver
