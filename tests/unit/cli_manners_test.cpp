// The command line's manners: suggestions for unknown words, shell
// completions read from the option tables, escapes only where a terminal
// takes them. The lists of commands and flags are read from `sdfc --help`,
// the tables' own rendering, never written out here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <set>
#include <sstream>

#include "test_util.h"

namespace sdf::test {
namespace {

std::string example(const char* name) { return source_dir() + "/examples/" + name; }

// The lines of `sdfc ARGS --help` under the heading (e.g. "Subcommands:"),
// up to the next blank line.
std::vector<std::string> help_section(const std::string& args, const std::string& heading) {
  std::string out;
  EXPECT_EQ(run_sdfc(args + " --help", &out), 0) << args;
  std::istringstream in(out);
  std::vector<std::string> lines;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line == heading) inside = true;
    else if (line.empty()) inside = false;
    else if (inside) lines.push_back(line);
  }
  return lines;
}

// Every subcommand --help lists.
std::vector<std::string> subcommands() {
  std::vector<std::string> names;
  for (const std::string& line : help_section("", "Subcommands:")) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    names.push_back(name);
  }
  return names;
}

// Every long option of the subcommand, as `sdfc SUB --help` lists it.
std::vector<std::string> long_flags(const std::string& sub) {
  std::vector<std::string> flags;
  for (const std::string& line : help_section(sub, "Options:")) {
    if (line.compare(0, 3, "  -") != 0) continue;  // a description's second line
    std::stringstream names(line.substr(2, line.find(' ', 2) - 2));
    for (std::string name; std::getline(names, name, ',');)
      if (name.compare(0, 2, "--") == 0) flags.push_back(name);
  }
  return flags;
}

TEST(CliManners, TheTablesAreRead) {
  std::vector<std::string> subs = subcommands();
  EXPECT_GE(subs.size(), 10u);
  EXPECT_NE(std::find(subs.begin(), subs.end(), "render"), subs.end());
  std::vector<std::string> flags = long_flags("render");
  EXPECT_NE(std::find(flags.begin(), flags.end(), "--output"), flags.end());
  EXPECT_NE(std::find(flags.begin(), flags.end(), "--shader-budget"), flags.end());
}

TEST(CliManners, AnUnknownCommandGetsASuggestion) {
  std::string err;
  EXPECT_EQ(run_sdfc("rendr x.sdf", nullptr, &err), 2);
  EXPECT_NE(err.find("sdfc: error: unknown command 'rendr'; did you mean 'render'?"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("frobnicate", nullptr, &err), 2);
  EXPECT_NE(err.find("unknown command 'frobnicate'; the choices are: "), std::string::npos) << err;
  for (const std::string& sub : subcommands()) EXPECT_NE(err.find(sub), std::string::npos) << sub;
  EXPECT_EQ(run_sdfc("", nullptr, &err), 2) << "no command at all: CLI11's own message";
  EXPECT_NE(err.find("A subcommand is required"), std::string::npos) << err;
}

TEST(CliManners, AnUnknownFlagGetsASuggestion) {
  std::string err, arms = example("arms.sdf");
  EXPECT_EQ(run_sdfc("render " + arms + " -o /dev/null --szie 64x64", nullptr, &err), 2);
  EXPECT_NE(err.find("sdfc: error: render has no option '--szie'; did you mean '--size'?"), std::string::npos) << err;
  // Before CLI11's complaint about the missing -o: the typo is the news.
  EXPECT_EQ(run_sdfc("render --stpes 9 " + arms, nullptr, &err), 2);
  EXPECT_NE(err.find("render has no option '--stpes'; did you mean '--set render.steps=9'?"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("trace " + arms + " --pixel 1,1 --ao-samples=3", nullptr, &err), 2);
  EXPECT_NE(err.find("did you mean '--set render.ao_samples=3'?"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("--hlep", nullptr, &err), 2);
  EXPECT_NE(err.find("sdfc has no option '--hlep'; did you mean '--help'?"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("render -x " + arms, nullptr, &err), 2);
  EXPECT_NE(err.find("render has no option '-x'"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("check " + arms + " --frobnicate", nullptr, &err), 2);
  EXPECT_NE(err.find("check has no option '--frobnicate'\n"), std::string::npos) << err;
  // Every command refuses an unknown flag with its usage status and the
  // message, and knows every flag its --help lists (no false alarm; the
  // command may refuse the line for another reason, a missing scene).
  for (const std::string& sub : subcommands()) {
    EXPECT_EQ(run_sdfc(sub + " --no-such-flag", nullptr, &err), 2) << sub;
    EXPECT_NE(err.find(sub + " has no option '--no-such-flag'"), std::string::npos) << sub << "\n" << err;
    for (const std::string& flag : long_flags(sub)) {
      run_sdfc(sub + " " + flag + " > /dev/null", nullptr, &err);
      EXPECT_EQ(err.find("has no option"), std::string::npos) << sub << " " << flag << "\n" << err;
    }
  }
}

// The words bash's completion of `sdfc completions bash` offers for the
// command line `words` (bash words; the cursor at the end of the last).
std::set<std::string> bash_completes(const std::string& script, const std::string& words) {
  TempDir dir("completion");
  write_file(dir.path / "sdfc.bash", script);
  write_file(dir.path / "complete.bash", "source " + (dir.path / "sdfc.bash").string() + "\nCOMP_WORDS=(" + words +
                                             ")\nCOMP_CWORD=$(( ${#COMP_WORDS[@]} - 1 ))\n_sdfc\n"
                                             "printf '%s\\n' \"${COMPREPLY[@]}\"\n");
  FILE* pipe = ::popen(("bash " + (dir.path / "complete.bash").string()).c_str(), "r");
  std::set<std::string> offered;
  char line[4096];
  while (pipe && std::fgets(line, sizeof line, pipe))
    if (std::string word(line, std::strcspn(line, "\n")); !word.empty()) offered.insert(word);
  if (pipe) ::pclose(pipe);
  return offered;
}

bool installed(const char* program) { return std::system(("command -v " + std::string(program) + " > /dev/null").c_str()) == 0; }

// The bash script offers every command and each command's every flag, as
// --help lists them, and completes what is typed; it is valid bash.
TEST(CliManners, BashCompletesFromTheTables) {
  std::string script;
  ASSERT_EQ(run_sdfc("completions bash", &script), 0);
  TempDir dir("completion");
  write_file(dir.path / "sdfc.bash", script);
  EXPECT_EQ(std::system(("bash -n " + (dir.path / "sdfc.bash").string()).c_str()), 0) << script;
  EXPECT_EQ(bash_completes(script, "sdfc ren"), std::set<std::string>{"render"});
  EXPECT_EQ(bash_completes(script, "sdfc check --format ''"), (std::set<std::string>{"text", "json"}));
  EXPECT_EQ(bash_completes(script, "sdfc render scene.sdf --outp"), std::set<std::string>{"--output"});
  std::set<std::string> commands = bash_completes(script, "sdfc ''");
  for (const std::string& sub : subcommands()) {
    EXPECT_TRUE(commands.count(sub)) << sub;
    std::set<std::string> flags = bash_completes(script, "sdfc " + sub + " --");
    std::vector<std::string> listed = long_flags(sub);
    EXPECT_EQ(flags, std::set<std::string>(listed.begin(), listed.end())) << sub;
  }
  EXPECT_TRUE(commands.count("completions"));
}

// The text of the zsh script's case for a command, or of the fish lines for
// it.
std::string zsh_case(const std::string& script, const std::string& sub) {
  size_t at = script.find("\n        " + sub + ")\n");
  return at == std::string::npos ? "" : script.substr(at, script.find(";;", at) - at);
}
std::string fish_lines(const std::string& script, const std::string& sub) {
  std::istringstream in(script);
  std::string out;
  for (std::string line; std::getline(in, line);)
    if (line.find("'__fish_seen_subcommand_from " + sub + "'") != std::string::npos) out += line + "\n";
  return out;
}

// The zsh and fish scripts name every command and, in each command's part,
// its every flag (checked by zsh -n and fish -n where those are installed).
TEST(CliManners, ZshAndFishListEveryCommandAndFlag) {
  std::string zsh, fish;
  ASSERT_EQ(run_sdfc("completions zsh", &zsh), 0);
  ASSERT_EQ(run_sdfc("completions fish", &fish), 0);
  EXPECT_EQ(zsh.rfind("#compdef sdfc\n", 0), 0u);
  for (const std::string& sub : subcommands()) {
    EXPECT_NE(zsh.find("    '" + sub + ":"), std::string::npos) << sub;
    EXPECT_NE(fish.find("-f -a " + sub + " -d '"), std::string::npos) << sub;
    std::string z = zsh_case(zsh, sub), f = fish_lines(fish, sub);
    for (const std::string& flag : long_flags(sub)) {
      bool named = false;  // '--size'... or {-o,--output}: the whole name
      for (char end : std::string("'},")) named |= z.find(flag + end) != std::string::npos;
      EXPECT_TRUE(named) << sub << " " << flag;
      EXPECT_NE(f.find(" -l " + flag.substr(2) + " "), std::string::npos) << sub << " " << flag;
    }
  }
  TempDir dir("completion");
  for (auto [shell, text] : {std::pair<const char*, std::string*>{"zsh", &zsh}, {"fish", &fish}}) {
    if (!installed(shell)) continue;  // not a dependency of sdfc: checked where present
    write_file(dir.path / "script", *text);
    EXPECT_EQ(std::system((std::string(shell) + " -n " + (dir.path / "script").string()).c_str()), 0) << shell;
  }
}

// What sdfc ARGS writes to a terminal (stdout and stderr together, through
// script(1)'s pseudo-terminal), with env ("NAME=value ...") in its
// environment; nullopt when script(1) is not here.
std::optional<std::string> on_terminal(const std::string& env, const std::string& args) {
  if (std::system("command -v script > /dev/null 2>&1") != 0) return std::nullopt;
  std::string cmd = "env " + env + " script -qec '" + std::string(SDFC_BINARY) + " " + args + "' /dev/null < /dev/null";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return std::nullopt;
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
  ::pclose(pipe);
  return text;
}

bool has_escape(const std::string& text) { return text.find('\x1b') != std::string::npos; }

// Colour and the progress line's erase-line only on a terminal that takes
// them: not with NO_COLOR set (any value, empty too), not with TERM=dumb,
// not into a file or a pipe.
TEST(CliManners, EscapesOnlyWhereATerminalTakesThem) {
  TempDir dir("manners");
  std::string bad = (dir.path / "bad.sdf").string(), png = (dir.path / "f%04d.png").string();
  write_file(bad, "scene = spehre(1)\n");
  std::string check = "check " + bad, frames = "render " + example("arms.sdf") + " -o " + png +
                                                " --size 8x8 --frames 2 --backend cpu --verbose";
  std::optional<std::string> coloured = on_terminal("TERM=xterm", check);
  if (!coloured) GTEST_SKIP() << "no script(1) here";
  EXPECT_TRUE(has_escape(*coloured)) << "a terminal gets colour: " << *coloured;
  EXPECT_NE(coloured->find("spehre"), std::string::npos) << *coloured;
  std::optional<std::string> progress = on_terminal("TERM=xterm", frames);
  EXPECT_NE(progress->find("\x1b[K"), std::string::npos) << "the progress line redrawn in place: " << *progress;
  for (const char* env : {"TERM=dumb", "TERM=xterm NO_COLOR=1", "TERM=xterm NO_COLOR="}) {
    for (const std::string& args : {check, frames}) {
      std::string text = on_terminal(env, args).value_or("");
      EXPECT_FALSE(has_escape(text)) << env << " " << args << "\n" << text;
      EXPECT_NE(text.find(args == check ? "spehre" : "frame 2 of 2 written"), std::string::npos) << env << "\n" << text;
    }
  }
  std::string err;
  EXPECT_EQ(run_sdfc(check, nullptr, &err, "TERM=xterm"), 1);
  EXPECT_FALSE(has_escape(err)) << "not a terminal: " << err;
}

// The lines of the render report that name a part of the scene ("  at
// FILE:LINE:COL 'text'...").
std::vector<std::string> part_lines(const std::string& report) {
  std::istringstream in(report);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (line.compare(0, 11, "sdfc:   at ") == 0) lines.push_back(line);
  return lines;
}

// The render report names each part of the scene once: a repeat's
// neighbour copies (four here, over x and z) are one line that says so,
// and two parts of their own stay two lines.
TEST(CliManners, TheReportListsEachPartOnce) {
  TempDir dir("manners");
  std::string scene = (dir.path / "copies.sdf").string(), two = (dir.path / "two.sdf").string();
  write_file(scene, "scene = union(plane(vec3(0, 1, 0), 1),\n"
                    "  repeat(sphere(0.3) + 0.05 * sin(9 * p.x) * sin(9 * p.y), vec3(2, 0, 2), neighbours: 1))\n");
  write_file(two, "scene = union(sphere(0.3) + 0.05 * sin(9 * p.x),\n"
                  "  translate(sphere(0.3) + 0.05 * sin(9 * p.y), vec3(1, 0, 0)))\n");
  std::string png = (dir.path / "out.png").string(), err;
  ASSERT_EQ(run_sdfc("render " + scene + " -o " + png + " --size 32x18 --backend cpu --verbose", nullptr, &err), 0) << err;
  std::vector<std::string> lines = part_lines(err);
  ASSERT_EQ(lines.size(), 1u) << err;
  EXPECT_NE(lines[0].find(":2:10 'sphere(0.3)"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("(4 copies): L <= "), std::string::npos) << lines[0];
  EXPECT_NE(err.find(" 1 part(s) stepped on their own"), std::string::npos) << err;
  ASSERT_EQ(run_sdfc("render " + two + " -o " + png + " --size 32x18 --backend cpu --verbose", nullptr, &err), 0) << err;
  lines = part_lines(err);
  ASSERT_EQ(lines.size(), 2u) << err;
  EXPECT_NE(lines[0].find(":1:15 "), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find(":2:13 "), std::string::npos) << lines[1];
  for (const std::string& line : lines) EXPECT_EQ(line.find("copies"), std::string::npos) << line;
}

// The number after `key` on the first line of text that has it; NaN when
// no line has it.
double number_after(const std::string& text, const std::string& key, size_t from = 0) {
  size_t at = text.find(key, from);
  return at == std::string::npos ? NAN : std::strtod(text.c_str() + at + key.size(), nullptr);
}

// What trace shows of one hit's secondary rays, read back: the AO as
// printed, the AO recomputed from the printed samples, and the product of
// the printed shadow marches' results.
struct Secondary {
  bool hit = false;
  double ao = NAN, ao_from_samples = NAN, shadow = 1, least_shadow = 1;
};
Secondary read_secondary(const std::string& trace) {
  Secondary r;
  r.hit = trace.find("\nhit point ") != std::string::npos;
  if (!r.hit) return r;
  r.ao = number_after(trace, "\nambient occlusion ");
  double strength = number_after(trace, "ao = clamp(1 - "), occlusion = 0;
  for (size_t at = 0; (at = trace.find("\n  sample ", at + 1)) != std::string::npos;) {
    double offset = number_after(trace, " at ", at), d = number_after(trace, "distance ", at), w = number_after(trace, "weight ", at);
    occlusion += w * (offset - d);
  }
  r.ao_from_samples = std::clamp(1 - strength * occlusion, 0.0, 1.0);
  for (size_t at = 0; (at = trace.find(": shadow ", at + 1)) != std::string::npos;) {
    double sh = std::strtod(trace.c_str() + at + 9, nullptr);
    r.shadow *= sh, r.least_shadow = std::min(r.least_shadow, sh);
  }
  return r;
}

// A grey view's byte for the value v, as the renderer writes it at gamma 1
// (cpu_steps.h exact_grey, then unorm8): within half a step of v * 255,
// plus the printed digits' rounding.
bool grey_byte_is(uint8_t byte, double v) {
  double exact = (v >= 1 ? 1 : std::min(v, 254.0 / 255.0)) * 255;
  return std::abs(exact - byte) <= 0.5 + 255 * 5e-7;
}

// trace replays the AO samples and the shadow marches of its pixel as the
// CPU renderer computes them: the printed samples give the printed AO, and
// the AO and shadow views of a CPU render show, at each traced pixel, the AO
// and the product of the traced shadows.
TEST(CliManners, TraceReplaysTheShadowAndAoRaysOfItsPixel) {
  TempDir dir("manners");
  std::string scene = (dir.path / "ball.sdf").string();
  write_file(scene, "scene = union(plane(vec3(0, 1, 0), 1), sphere(0.6))\n");
  std::string flags = " --size 48x27 --set render.gamma=1 --eye 1,2.5,4 --target -0.5,-0.6,-0.5";
  std::string ao_png = (dir.path / "ao.png").string(), sh_png = (dir.path / "sh.png").string(), err;
  ASSERT_EQ(run_sdfc("render " + scene + " --backend cpu --view ao -o " + ao_png + flags, nullptr, &err), 0) << err;
  ASSERT_EQ(run_sdfc("render " + scene + " --backend cpu --view shadow -o " + sh_png + flags, nullptr, &err), 0) << err;
  std::optional<Image> ao = read_png(ao_png), sh = read_png(sh_png);
  ASSERT_TRUE(ao && sh);
  int hits = 0, shadowed = 0;
  for (int y = 1; y < 27; y += 5)
    for (int x = 1; x < 48; x += 4) {
      std::string trace;
      ASSERT_EQ(run_sdfc("trace " + scene + " --pixel " + std::to_string(x) + "," + std::to_string(y) + flags, &trace, &err), 0) << err;
      Secondary r = read_secondary(trace);
      if (!r.hit) continue;
      ++hits, shadowed += r.least_shadow < 0.9;
      EXPECT_NEAR(r.ao_from_samples, r.ao, 5e-5) << x << "," << y << "\n" << trace;
      EXPECT_NE(trace.find("    step   1  t "), std::string::npos) << trace;
      size_t px = (static_cast<size_t>(y) * 48 + static_cast<size_t>(x)) * 4;
      EXPECT_TRUE(grey_byte_is(ao->rgba[px], r.ao_from_samples)) << x << "," << y << ": " << int(ao->rgba[px]) << " vs " << r.ao;
      EXPECT_TRUE(grey_byte_is(sh->rgba[px], r.shadow)) << x << "," << y << ": " << int(sh->rgba[px]) << " vs " << r.shadow;
    }
  EXPECT_GE(hits, 10);
  EXPECT_GE(shadowed, 1) << "a traced pixel in shadow";
}

}  // namespace
}  // namespace sdf::test
