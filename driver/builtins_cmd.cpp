// sdfc builtins: the language's built-in functions with their parameters
// (compiler/builtins.h), then the render blocks' entries (compiler/blocks.h).
#include <algorithm>
#include <cstdio>
#include <string_view>
#include <vector>

#include "blocks.h"
#include "builtins.h"
#include "commands.h"
#include "driver.h"

namespace sdf::driver {
namespace {

// Grouped in the order each group first appears in the table (a group's
// rows need not be adjacent there).
int cmd_builtins() {
  std::vector<std::string_view> groups;
  for (const BuiltinDecl& d : builtins())
    if (std::find(groups.begin(), groups.end(), d.group) == groups.end()) groups.push_back(d.group);
  for (std::string_view group : groups) {
    std::printf("%s%.*s:\n", group == groups.front() ? "" : "\n", static_cast<int>(group.size()), group.data());
    for (const BuiltinDecl& d : builtins())
      if (group == d.group) std::printf("  %s\n      %s\n", signature(d).c_str(), d.doc);
  }
  // The render blocks' entries, from the checker's table (compiler/blocks.h).
  std::printf("\nblocks (every entry optional; its default after '='):\n%s", describe_blocks().c_str());
  return kOk;
}

}  // namespace

Command add_builtins_command(CLI::App& app) {
  return {app.add_subcommand("builtins", "List the built-in functions with their parameters, and the render blocks' entries"),
          cmd_builtins};
}

}  // namespace sdf::driver
