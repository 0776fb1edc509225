// sdfc check: parse and check a scene; its diagnostics for people on stderr,
// or with --format json as JSON lines (diagnostics.h) on standard output.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "driver.h"

namespace sdf::driver {
namespace {

struct CheckArgs {
  std::string path, format = "text";
};

// --format json writes the diagnostics as JSON lines on standard output,
// where a tool reading them finds nothing else: stderr keeps what is said to
// a person (a file that cannot be read, how many warnings were not listed).
// The exit status is the text form's.
int cmd_check(const CheckArgs& a) {
  if (a.format == "text") return load(a.path) ? kOk : kInputError;
  std::optional<Compilation> c = compile_file(a.path);
  if (!c) return kInputError;
  std::fputs(render_all_json(*c->source, c->diags).c_str(), stdout);
  if (int n = c->diags.dropped_warnings(); n > 0)
    std::fprintf(stderr, "sdfc: %d more warning%s not listed\n", n, n == 1 ? "" : "s");
  return c->diags.has_errors() ? kInputError : kOk;
}

}  // namespace

Command add_check_command(CLI::App& app) {
  auto a = std::make_shared<CheckArgs>();
  auto* check = app.add_subcommand("check", "Parse and check a scene; diagnostics on stderr, or as JSON lines on stdout");
  check->add_option("SCENE", a->path, "the .sdf file ('-' for standard input)")->required();
  check->add_option("--format", a->format,
                    "text (for people, on stderr) or json (one object per diagnostic and line, on stdout, for editors and CI)")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  add_import_flag(check);
  return {check, [a] { return cmd_check(*a); }};
}

}  // namespace sdf::driver
