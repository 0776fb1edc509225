// Text from outside as data (compiler/escape.h): each sink's function on
// backquotes, line breaks, "<!--<script>", ESC sequences, NUL, bidi controls
// and invalid UTF-8, read back by the sink's own reader where the machine has
// one (gnuplot, glslang); then sdfc's commands given files with such names,
// their outputs checked where the text lands.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "escape.h"
#include "glsl_validate.h"
#include "source.h"
#include "test_util.h"

extern char** environ;

namespace sdf::test {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kHostile = {
    "bq`touch PWNED`",
    "two\nlines\n#define X 1\n",
    "<!--<script>",
    "</script><script>alert(1)</script>",
    "\x1b[31mred\x1b[0m\x1b]0;title\x07",
    std::string("nul\0byte", 8),
    "bidi \xE2\x80\xAE" "txt.exe \xE2\x80\xA8 \xE2\x80\xA9",
    "bad \xFF\xFE utf8 \xC3",
    "c1 \xC2\x9B" "31m",
    "quotes ' \" \\ '' \\\"",
    "csv,=1+2,\"x\"",
    "md *em* _u_ [l](x) | # `code` <b>",
    "@macro $data EOD",
};

bool valid_utf8(const std::string& s) { return first_invalid_utf8(s) == s.size(); }

bool has_control(const std::string& s, bool newline_ok = false) {
  for (size_t i = 0; i < s.size(); i += char_length(s, i)) {
    uint32_t cp = code_point(s, i);
    if (newline_ok && cp == '\n') continue;
    if (cp < 0x20 || (cp >= 0x7F && cp <= 0x9F) || (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069))
      return true;
  }
  return false;
}

// Decodes a JSON string literal (the whole of text); nullopt when it is not one.
std::optional<std::string> json_decode(const std::string& text) {
  if (text.size() < 2 || text.front() != '"' || text.back() != '"') return std::nullopt;
  std::string out;
  for (size_t i = 1; i + 1 < text.size(); ++i) {
    auto u = static_cast<unsigned char>(text[i]);
    if (u < 0x20 || u == '"') return std::nullopt;
    if (u != '\\') { out += text[i]; continue; }
    char e = text[++i];
    if (e == 'u') {
      auto cp = static_cast<unsigned>(std::stoul(text.substr(i + 1, 4), nullptr, 16));
      i += 4;
      if (cp < 0x80) out += static_cast<char>(cp);
      else if (cp < 0x800) out += {static_cast<char>(0xC0 | (cp >> 6)), static_cast<char>(0x80 | (cp & 0x3F))};
      else out += {static_cast<char>(0xE0 | (cp >> 12)), static_cast<char>(0x80 | ((cp >> 6) & 0x3F)), static_cast<char>(0x80 | (cp & 0x3F))};
    } else {
      const std::string from = "\"\\/bfnrt", to = "\"\\/\b\f\n\r\t";
      size_t k = from.find(e);
      if (k == std::string::npos) return std::nullopt;
      out += to[k];
    }
  }
  return out;
}

TEST(Escape, TerminalTextIsOneLineWithoutControls) {
  for (const std::string& s : kHostile) {
    std::string t = terminal_text(s);
    EXPECT_FALSE(has_control(t)) << t;
    EXPECT_TRUE(valid_utf8(t)) << t;
  }
  EXPECT_EQ(terminal_text("a\x1b[31mb\n\xFF"), "a\\e[31mb\\n\\xFF");
  EXPECT_EQ(terminal_text("caf\xC3\xA9 \xE2\x80\xAE"), "caf\xC3\xA9 \\u{202E}");
}

TEST(Escape, GlslCommentsStayOneCommentLine) {
  for (const std::string& s : kHostile) {
    std::string c = glsl_comment_text(s);
    for (char ch : c) EXPECT_TRUE(ch >= 0x20 && ch < 0x7F) << c;
    // A shader whose only line after the comment is valid: the name adds no code.
    std::string shader = "#version 330 core\n// from " + c + ". Do not edit.\nout vec4 o;\nvoid main() { o = vec4(1); }\n";
    GlslCheck check = validate_glsl(shader, ShaderStage::Fragment);
    EXPECT_TRUE(check.ok) << c << "\n" << check.log;
  }
  EXPECT_EQ(glsl_comment_text("a\\\nb"), "a\\\\\\x0Ab");
}

TEST(Escape, JsonStringsDecodeBackAndAreSafeInScript) {
  for (const std::string& s : kHostile) {
    std::string j = json_string(s);
    for (const char* bad : {"<", ">", "&", "\xE2\x80\xA8", "\xE2\x80\xA9"}) EXPECT_EQ(j.find(bad), std::string::npos) << j;
    std::optional<std::string> back = json_decode(j);
    ASSERT_TRUE(back) << j;
    if (valid_utf8(s) && s.find('\0') == std::string::npos) {
      EXPECT_EQ(*back, s);
    }
  }
}

TEST(Escape, HtmlTextHasNoMarkup) {
  for (const std::string& s : kHostile) {
    std::string h = html_text(s);
    for (char c : {'<', '>', '"', '\''}) EXPECT_EQ(h.find(c), std::string::npos) << h;
    for (size_t at = h.find('&'); at != std::string::npos; at = h.find('&', at + 1)) {
      bool ref = false;
      for (const char* r : {"&amp;", "&lt;", "&gt;", "&quot;", "&#39;"}) ref = ref || h.compare(at, std::strlen(r), r) == 0;
      EXPECT_TRUE(ref) << h;
    }
    EXPECT_TRUE(valid_utf8(h)) << h;
  }
}

TEST(Escape, CsvFieldsReadBackAsOneField) {
  for (const std::string& s : kHostile) {
    std::string f = csv_field(s);
    // One RFC 4180 field: unquoted without separators, or quoted with quotes doubled.
    if (f.front() == '"') {
      ASSERT_EQ(f.back(), '"') << f;
      std::string inner = f.substr(1, f.size() - 2);
      for (size_t at = inner.find('"'); at != std::string::npos; at = inner.find('"', at + 2))
        EXPECT_EQ(inner[at + 1], '"') << f;
    } else {
      EXPECT_EQ(f.find_first_of(",\"\n\r"), std::string::npos) << f;
    }
    EXPECT_TRUE(valid_utf8(f));
  }
  EXPECT_EQ(csv_field("=1+2"), "'=1+2");
  EXPECT_EQ(csv_field("a,\"b\""), "\"a,\"\"b\"\"\"");
  EXPECT_EQ(csv_field("steps=64"), "steps=64");
}

TEST(Escape, MarkdownTextAndCodeHoldNoMarkup) {
  for (const std::string& s : kHostile) {
    std::string m = markdown_text(s);
    for (size_t i = 0; i < m.size(); ++i) {
      if (m[i] == '\\') { ++i; continue; }
      EXPECT_EQ(std::string("<>*_`[]|#").find(m[i]), std::string::npos) << m;
    }
    EXPECT_FALSE(has_control(m)) << m;
    std::string c = markdown_code(s);
    size_t fence = c.find_first_not_of('`');
    std::string inner = c.substr(fence, c.size() - 2 * fence);
    EXPECT_EQ(inner.find(std::string(fence, '`')), std::string::npos) << c;
    EXPECT_FALSE(has_control(c)) << c;
  }
  EXPECT_EQ(markdown_code("a`b"), "``a`b``");
  EXPECT_EQ(markdown_code("`a"), "`` `a ``");
}

// ---- Real readers and real commands.

struct Ran {
  int status = -1;
  std::string out, err;
};

// Runs argv in cwd with no shell, so that any name reaches sdfc as it is.
Ran run_in(const fs::path& cwd, std::vector<std::string> argv) {
  fs::path out = cwd / ".out", err = cwd / ".err";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  Ran r;
  if (posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ) == 0) {
    int status = 0;
    waitpid(pid, &status, 0);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  posix_spawn_file_actions_destroy(&fa);
  r.out = read_file(out);
  r.err = read_file(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

struct Dir {
  fs::path path;
  explicit Dir(const std::string& name) : path(fs::temp_directory_path() / ("sdfc_escape_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
};

// A file name for each hostile text that a file system can hold.
std::vector<std::string> hostile_names() {
  std::vector<std::string> out;
  for (std::string s : kHostile) {
    std::replace(s.begin(), s.end(), '/', '_');
    if (s.find('\0') == std::string::npos) out.push_back(s + ".sdf");
  }
  return out;
}

// gnuplot reads both string forms as the text (no command run, no macro), and
// only the single-quoted one in a command.
TEST(Escape, GnuplotReadsItsStringsAsText) {
  Dir d("gnuplot");
  for (const std::string& s : kHostile) {
    std::string script = "set terminal dumb\n$d << EOD\n" + gnuplot_datum(s) + " 1 2\nEOD\nset title " + gnuplot_string(s) +
                         "\nprint " + gnuplot_string(s) + "\nplot $d using 2:3:1 with labels\n";
    write_file(d.path / "t.gp", script);
    Ran r = run_in(d.path, {"gnuplot", "t.gp"});
    ASSERT_NE(r.status, -1) << "gnuplot is not installed (setup.sh installs gnuplot-nox)";
    EXPECT_EQ(r.status, 0) << script << r.err;
    EXPECT_FALSE(fs::exists(d.path / "PWNED")) << script;
    bool plain = std::none_of(s.begin(), s.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20; });
    if (plain && !has_control(s) && valid_utf8(s)) {
      std::string shown = s;
      for (size_t at; (at = shown.find('\'')) != std::string::npos;) shown.replace(at, 1, "\xE2\x80\x99");
      EXPECT_NE(r.err.find(shown), std::string::npos) << "print did not give the text back: " << r.err;
    }
  }
}

// R3-1: a scene named with a backquoted command runs nothing in tradeoff,
// and every file tradeoff writes carries the name escaped for its reader.
TEST(EscapeCommands, TradeoffRunsNothingFromAName) {
  Dir d("tradeoff");
  for (const std::string& name : hostile_names()) {
    write_file(d.path / name, "scene = sphere(1)\n");
    Ran r = run_in(d.path, {SDFC_BINARY, "tradeoff", name, "--size", "16x9", "--runs", "1", "--backend", "cpu", "-o", "out"});
    EXPECT_EQ(r.status, 0) << name << "\n" << r.err;
    EXPECT_FALSE(fs::exists(d.path / "PWNED")) << "a command ran from the name " << name;
    EXPECT_FALSE(fs::exists(d.path / "out" / "PWNED"));
    EXPECT_FALSE(has_control(r.err, true)) << r.err;
    std::string md = read_file(d.path / "out" / "tradeoff.md");
    std::string head = md.substr(0, md.find('`'));  // what precedes the command's code span
    for (size_t at = head.find('<'); at != std::string::npos; at = head.find('<', at + 1))
      EXPECT_EQ(head[at - 1], '\\') << "markup outside the code span: " << head;
    EXPECT_NE(md.find("# sdfc tradeoff: " + markdown_text(name) + "\n"), std::string::npos) << md.substr(0, 200);
    std::string title = gnuplot_string(name + ", 16x9");
    EXPECT_NE(read_file(d.path / "out" / "pareto.gp").find(" title " + title.substr(0, title.size() - 1)), std::string::npos);
    EXPECT_TRUE(fs::exists(d.path / "out" / "pareto.png"));
    fs::remove(d.path / name);
  }
}

// R3-5: a name's second line never reaches a shader as code, on any target,
// and glslang accepts each shader as it is.
TEST(EscapeCommands, ShadersCarryTheNameInOneCommentLine) {
  Dir d("glsl");
  for (const std::string& name : hostile_names()) {
    write_file(d.path / name, "scene = sphere(1)\n");
    for (const char* target : {"gl330", "shadertoy", "webgl2", "vulkan", "library"}) {
      Ran r = run_in(d.path, {SDFC_BINARY, "glsl", name, "--target", target});
      ASSERT_EQ(r.status, 0) << name << " " << target << "\n" << r.err;
      size_t at = r.out.find("// Generated by sdfc");
      ASSERT_NE(at, std::string::npos) << r.out.substr(0, 300);
      std::string line = r.out.substr(at, r.out.find('\n', at) - at);
      EXPECT_NE(line.find(glsl_comment_text(name) + ". Do not edit."), std::string::npos) << line;
      EXPECT_EQ(r.out.find("\n#define X"), std::string::npos) << target;
    }
    fs::remove(d.path / name);
  }
}

// R3-4: html's page keeps a hostile name out of its markup and its script.
TEST(EscapeCommands, HtmlKeepsTheNameOutOfMarkupAndScript) {
  Dir d("html");
  for (const std::string& name : hostile_names()) {
    write_file(d.path / name, "scene = sphere(1)\n");
    Ran r = run_in(d.path, {SDFC_BINARY, "html", name, "-o", "page.html"});
    ASSERT_EQ(r.status, 0) << name << "\n" << r.err;
    std::string page = read_file(d.path / "page.html");
    EXPECT_EQ(page.find("<!--<script>"), std::string::npos) << name;
    EXPECT_EQ(page.find("alert(1)</script>"), std::string::npos) << name;
    EXPECT_EQ(page.find("\x1b"), std::string::npos) << name;
    EXPECT_NE(page.find(json_string(name)), std::string::npos) << name;
    fs::remove(d.path / name);
  }
}

// Terminal output: a name or a --set name with control bytes reaches stderr
// escaped, in diagnostics and in the driver's own messages.
TEST(EscapeCommands, DiagnosticsShowNamesWithoutControlBytes) {
  Dir d("terminal");
  for (const std::string& name : hostile_names()) {
    write_file(d.path / name, "scene = spehre(1)\n");
    for (std::vector<std::string> args : {std::vector<std::string>{"check", name}, {"eval", name, "--at", "0,0,0"},
                                          {"check", name + ".missing"}, {"render", name, "-o", name + ".png"}}) {
      args.insert(args.begin(), SDFC_BINARY);
      Ran r = run_in(d.path, args);
      EXPECT_EQ(r.status, 1) << name << " " << args[1] << "\n" << r.err;
      EXPECT_FALSE(has_control(r.err, true)) << terminal_text(r.err);
      EXPECT_TRUE(valid_utf8(r.err)) << terminal_text(r.err);
      EXPECT_NE(r.err.find(terminal_text(name)), std::string::npos) << r.err;
    }
    fs::remove(d.path / name);
  }
  write_file(d.path / "p.sdf", "param r = 1 in [0, 2]\nscene = sphere(r)\n");
  for (const std::string& s : kHostile) {
    if (s.find('\0') != std::string::npos) continue;
    Ran r = run_in(d.path, {SDFC_BINARY, "eval", "p.sdf", "--at", "0,0,0", "--set", s + "=1"});
    EXPECT_EQ(r.status, 2) << terminal_text(s) << "\n" << r.err;
    EXPECT_FALSE(has_control(r.err, true)) << terminal_text(r.err);
  }
}

}  // namespace
}  // namespace sdf::test
