// sdfc: the command line. Registers the commands of commands.h's table,
// parses the arguments, runs the command given and chooses the exit status:
// 0 success, 1 errors in the inputs (the scene or a points file) or an
// output that cannot be written, 2 usage errors, 3 no GL context, 70 a
// generated shader that glslang or the driver rejects, and 128 + N after
// signal N (SIGINT, SIGTERM, SIGHUP). Outputs go through output.h.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "driver.h"
#include "escape.h"
#include "render_cmd.h"

namespace sdf::driver {
namespace {

// An option given an empty value (`--bounds ""`, `--eye ""`, `-o ""`) is a
// usage error naming it: empty would otherwise read as "not given".
void refuse_empty_values(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands())
    for (const CLI::Option* opt : sub->get_options())
      for (const std::string& value : opt->results())
        if (value.empty() && opt->count() > 0)
          throw UsageError{(opt->get_lnames().empty() ? opt->get_name(true) : "--" + opt->get_lnames()[0]) +
                           " needs a value, got ''"};
}

// Every row of the table, registered in order; a row whose registration adds
// a subcommand of another name is a bug in the table.
std::vector<Command> add_commands(CLI::App& app) {
  std::vector<Command> commands;
  for (const CommandRow& row : kCommands) {
    commands.push_back(row.add(app));
    if (commands.back().sub && commands.back().sub->get_name() != row.name)
      throw std::logic_error("the command table's row '" + std::string(row.name) + "' adds '" +
                             commands.back().sub->get_name() + "'");
  }
  return commands;
}

int run(int argc, char** argv) {
  catch_signals();
  CLI::App app{"sdfc: a compiler for signed distance field scenes"};
  app.set_version_flag("--version", std::string("sdfc ") + SDFC_VERSION);
  app.require_subcommand(1);
  std::vector<Command> commands = add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  try {
    refuse_empty_values(app);
    for (const Command& c : commands)
      if (c.sub && *c.sub) return c.run();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sdfc: error: %s\n", terminal_text(e.message).c_str());
    return kUsage;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "sdfc: error: %s\n", terminal_text(e.message).c_str());
    return kInputError;
  }
  return kUsage;
}

// Every command's standard output, CLI11's --help and --version included
// (std::cout writes through stdio's buffer), is checked once at the end: a
// write that failed on the way (the stream's error flag), the last buffered
// bytes and the close. A failed write is an error however well the rest went:
// exit 1, unless the command had already failed. A close that fails with
// EBADF after no failed write is a standard output that was never open and
// never written to: not an error.
int finish_stdout(int rc) {
  bool failed = std::ferror(stdout) || !std::cout.good();
  int why = failed ? errno : 0;
  if (std::fflush(stdout) != 0) failed = true, why = errno;
  if (std::fclose(stdout) != 0 && !failed && errno != EBADF) failed = true, why = errno;
  if (!failed) return rc;
  std::fprintf(stderr, "sdfc: error: cannot write standard output: %s\n", why ? std::strerror(why) : "a write failed");
  return rc == kOk ? kInputError : rc;
}

}  // namespace
}  // namespace sdf::driver

using namespace sdf::driver;

// Exit 70 is only for a generated shader that glslang or the driver rejects
// (and for a bug that throws); running out of memory on an input is an input
// error, and so is an output that cannot take the last buffered bytes.
int main(int argc, char** argv) {
  int rc = kOk;
  try {
    rc = run(argc, argv);
  } catch (const std::length_error&) {
    std::fprintf(stderr, "sdfc: error: the input asks for more memory than a string or array can hold\n");
    return kInputError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "sdfc: error: out of memory: the input needs more than this machine can give\n");
    return kInputError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sdfc: internal error: %s\n", e.what());
    return kInternal;
  }
  return finish_stdout(rc);
}
