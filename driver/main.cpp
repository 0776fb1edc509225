// sdfc: the command line. Registers the commands of commands.h's table,
// parses the arguments, runs the command given and chooses the exit status:
// 0 success, 1 errors in the inputs (the scene or a points file) or an
// output that cannot be written, 2 usage errors, 3 no GL context, 70 a
// generated shader that glslang or the driver rejects, and 128 + N after
// signal N (SIGINT, SIGTERM, SIGHUP). Outputs go through output.h. A line
// CLI11 refuses because of a word sdfc does not know (a command, an option)
// says which, with the closest name (the compiler's closest_name).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "diagnostics.h"
#include "driver.h"
#include "escape.h"
#include "knobs.h"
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

// "; did you mean 'render'?" when one of names is close to word (the
// compiler's closest_name), else "; the choices are: ..." when list_all.
std::string suggestion(const std::string& word, const std::vector<std::string>& names, bool list_all) {
  std::vector<std::string_view> views(names.begin(), names.end());
  std::string_view guess = closest_name(word, views);
  if (!guess.empty()) return "; did you mean '" + std::string(guess) + "'?";
  if (!list_all) return "";
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  return "; the choices are: " + all;
}

// A flag that names a render knob ("--steps 9", "--stpes=9") where the
// command takes --set: "; did you mean '--set render.steps=9'?"; else "".
std::string knob_suggestion(const CLI::App& sub, const std::string& flag, const std::string& value) {
  if (!sub.get_option_no_throw("--set")) return "";
  std::string name = flag.substr(2);
  std::replace(name.begin(), name.end(), '-', '_');
  std::vector<std::string_view> knobs;
  for (const render::Knob& k : render::knobs()) knobs.push_back(k.name);
  std::string_view knob = render::find_knob(name) ? std::string_view(name) : closest_name(name, knobs);
  if (knob.empty()) return "";
  return "; did you mean '--set render." + std::string(knob) + "=" + (value.empty() ? "VALUE" : terminal_text(value)) + "'?";
}

// The first option among args (up to a lone "--") that app, the command
// named name, does not declare: a long one ("--stpes", "--stpes=9") with a
// suggestion (a close option, or a render knob), or a single letter ("-x").
// Empty when there is none.
std::string unknown_flag(const CLI::App& app, const std::string& name, const std::vector<std::string>& args) {
  std::vector<std::string> names, letters;
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& l : o->get_snames()) letters.push_back("-" + l);
  }
  for (size_t i = 0; i < args.size() && args[i] != "--"; ++i) {
    const std::string& arg = args[i];
    bool letter = arg.size() == 2 && arg[0] == '-' && std::isalpha(static_cast<unsigned char>(arg[1]));
    if (letter && std::find(letters.begin(), letters.end(), arg) == letters.end())
      return name + " has no option '" + arg + "'";
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) continue;
    size_t eq = arg.find('=');
    std::string flag = arg.substr(0, eq);
    if (std::find(names.begin(), names.end(), flag) != names.end()) continue;
    std::string value = eq != std::string::npos ? arg.substr(eq + 1)
                        : i + 1 < args.size() && args[i + 1].compare(0, 1, "-") != 0 ? args[i + 1] : "";
    std::string why = suggestion(flag, names, false);
    if (why.empty()) why = knob_suggestion(app, flag, value);
    return name + " has no option '" + terminal_text(flag) + "'" + why;
  }
  return "";
}

// Why a command line CLI11 refused is wrong, when the reason is a word sdfc
// does not know: the command (the first word that is not an option) or a
// long option of the command. Empty when neither is the reason; CLI11's own
// message is then shown.
std::string unknown_word(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  auto word = std::find_if(args.begin(), args.end(), [](const std::string& a) { return a.empty() || a[0] != '-'; });
  std::string before = unknown_flag(app, "sdfc", {args.begin(), word});
  if (!before.empty() || word == args.end()) return before;
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == *word) return unknown_flag(*sub, sub->get_name(), {word + 1, args.end()});
    names.push_back(sub->get_name());
  }
  return "unknown command '" + terminal_text(*word) + "'" + suggestion(*word, names, true);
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
    std::string unknown = e.get_exit_code() == 0 ? "" : unknown_word(app, argc, argv);
    if (!unknown.empty()) {
      std::fprintf(stderr, "sdfc: error: %s\n", unknown.c_str());
      return kUsage;
    }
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
