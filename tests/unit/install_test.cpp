// sdfc as a library (issue 13 item 4): the public API of include/sdfc/ in
// process (sdfc_tests links libsdfc), then this build tree installed into a
// fresh prefix with `cmake --install`: the files a user gets, the embed
// example configured, built and run against the installed CMake package, the
// same program built with pkg-config, and the man page against --help.
#include <gtest/gtest.h>
#include <sdfc/sdfc.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <regex>
#include <sstream>

#include "glsl_validate.h"
#include "input.h"
#include "interp.h"
#include "tape.h"
#include "targets.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace sdf::test {
namespace {

const char* kSphere = "param radius = 1.0 in [0.5, 2.0]\nscene = min(sphere(radius), p.y + 1.0)\n";

// Runs a shell command; its stdout (stderr too with both) and exit status.
int shell(const std::string& cmd, std::string* out = nullptr, bool both = false) {
  FILE* pipe = ::popen((cmd + (both ? " 2>&1" : "")).c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
  int status = ::pclose(pipe);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool have(const std::string& tool) { return shell("command -v " + tool + " >/dev/null 2>&1") == 0; }

// A binary PPM (P6) as RGBA with alpha 255; empty on failure.
Image read_ppm(const fs::path& p) {
  std::string text = read_file(p);
  std::istringstream in(text);
  std::string magic;
  int w = 0, h = 0, max = 0;
  in >> magic >> w >> h >> max;
  in.get();
  Image out;
  size_t at = static_cast<size_t>(in.tellg());
  if (magic != "P6" || max != 255 || w <= 0 || h <= 0 || text.size() - at != size_t(w) * h * 3) return out;
  out.width = w;
  out.height = h;
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    for (size_t k = 0; k < 3; ++k) out.rgba.push_back(static_cast<uint8_t>(text[at + 3 * i + k]));
    out.rgba.push_back(255);
  }
  return out;
}

// Pixels whose RGB differs from the other image's; SIZE_MAX when the sizes differ.
size_t rgb_differences(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  if (a.size() != b.size()) return SIZE_MAX;
  size_t n = 0;
  for (size_t i = 0; i < a.size(); i += 4) n += a[i] != b[i] || a[i + 1] != b[i + 1] || a[i + 2] != b[i + 2];
  return n;
}

// Pixels unlike the top-left one (the sky): something was hit.
size_t unlike_corner(const std::vector<uint8_t>& rgba) {
  size_t n = 0;
  for (size_t i = 0; i < rgba.size(); i += 4)
    n += std::abs(rgba[i] - rgba[0]) + std::abs(rgba[i + 1] - rgba[1]) + std::abs(rgba[i + 2] - rgba[2]) > 24;
  return n;
}

// ---- The API in process.

TEST(Api, CompilesASceneWithItsParams) {
  sdfc::Compiled c = sdfc::compile(kSphere, {.name = "sphere.sdf"});
  ASSERT_TRUE(c.ok()) << (c.diagnostics.empty() ? "" : c.diagnostics[0].rendered);
  ASSERT_EQ(c.scene->params().size(), 1u);
  const sdfc::Param& p = c.scene->params()[0];
  EXPECT_EQ(p.name, "radius");
  EXPECT_EQ(p.value, 1.0);
  EXPECT_EQ(p.lo, 0.5);
  EXPECT_EQ(p.hi, 2.0);
  EXPECT_STREQ(sdfc::version(), SDFC_VERSION);
}

// The same ids, lines and columns as the compiler's own sink, and the text
// `sdfc check` prints.
TEST(Api, DiagnosticsAreData) {
  std::string text = "param radius = 1.0 in [0.5, 2.0]\n\nscene = spehre(radius)\n";
  sdfc::Compiled c = sdfc::compile(text, {.name = "broken.sdf"});
  EXPECT_FALSE(c.ok());
  Compilation inner = compile("broken.sdf", text);
  ASSERT_EQ(c.diagnostics.size(), inner.diags.all().size());
  ASSERT_FALSE(c.diagnostics.empty());
  const sdfc::Diagnostic& d = c.diagnostics[0];
  EXPECT_EQ(d.severity, sdfc::Severity::Error);
  EXPECT_EQ(d.id, diag_codes(inner)[0]);
  EXPECT_EQ(d.file, "broken.sdf");
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 9);
  EXPECT_NE(d.message.find("spehre"), std::string::npos) << d.message;
  TempDir dir("diag");
  write_file(dir.path / "broken.sdf", text);
  std::string err;
  EXPECT_EQ(run_sdfc("check " + (dir.path / "broken.sdf").string(), nullptr, &err), 1);
  EXPECT_NE(err.find(d.rendered.substr(d.rendered.find(':'))), std::string::npos) << err << "\n---\n" << d.rendered;
}

TEST(Api, CompileFileReadsImportsAndSaysWhyItCannotRead) {
  TempDir dir("file");
  write_file(dir.path / "lib.sdf", "fn ball(r) = sphere(r)\n");
  write_file(dir.path / "main.sdf", "import \"lib.sdf\"\nscene = ball(2.0)\n");
  sdfc::Compiled c = sdfc::compile_file((dir.path / "main.sdf").string());
  ASSERT_TRUE(c.ok()) << (c.diagnostics.empty() ? "" : c.diagnostics[0].rendered);
  double at[3] = {3, 0, 0}, d = 0;
  ASSERT_TRUE(sdfc::evaluate(*c.scene, at, 1, &d).ok());
  EXPECT_EQ(d, 1.0);
  sdfc::Compiled missing = sdfc::compile_file((dir.path / "none.sdf").string());
  EXPECT_FALSE(missing.ok());
  ASSERT_EQ(missing.diagnostics.size(), 1u);
  EXPECT_EQ(missing.diagnostics[0].id, "");
  EXPECT_NE(missing.diagnostics[0].message.find("cannot read"), std::string::npos);
}

// The ids of a Compiled's diagnostics, in order.
std::vector<std::string> ids_of(const sdfc::Compiled& c) {
  std::vector<std::string> out;
  for (const sdfc::Diagnostic& d : c.diagnostics) out.push_back(d.id);
  return out;
}

// A host's imports (issue 22): confined by default to the scene's folder and
// import_dirs, links resolved; off; or anywhere, as the sdfc command.
TEST(Api, ImportsAreConfinedByDefaultAndCanBeTurnedOff) {
  TempDir dir("confine");
  fs::create_directories(dir.path / "scenes/lib");
  fs::create_directories(dir.path / "private");
  write_file(dir.path / "scenes/lib/ball.sdf", "fn ball(r) = sphere(r)\n");
  write_file(dir.path / "private/ball.sdf", "fn ball(r) = box(vec3(r))\n");
  fs::create_symlink(dir.path / "private/ball.sdf", dir.path / "scenes/link.sdf");
  std::string main = (dir.path / "scenes/main.sdf").string();
  auto with = [&](const std::string& import, sdfc::Imports imports, std::vector<std::string> dirs = {}) {
    write_file(main, "import \"" + import + "\"\nscene = ball(1)\n");
    return sdfc::compile_file(main, dirs, imports);
  };
  EXPECT_TRUE(with("lib/ball.sdf", sdfc::Imports::Confined).ok());
  for (const std::string& outside : {std::string("../private/ball.sdf"), (dir.path / "private/ball.sdf").string(),
                                     std::string("link.sdf")}) {
    sdfc::Compiled c = with(outside, sdfc::Imports::Confined);
    ASSERT_EQ(ids_of(c), std::vector<std::string>{"E0007"}) << outside;
    EXPECT_EQ(c.diagnostics[0].file, main);
    EXPECT_EQ(c.diagnostics[0].line, 1);
    EXPECT_TRUE(with(outside, sdfc::Imports::Anywhere).ok()) << outside;
    // a folder given to import from is a root too
    EXPECT_TRUE(with(outside, sdfc::Imports::Confined, {(dir.path / "private").string()}).ok()) << outside;
  }
  EXPECT_EQ(ids_of(with("lib/ball.sdf", sdfc::Imports::None)), std::vector<std::string>{"E0232"});
  // the default of compile_file and of CompileOptions
  write_file(main, "import \"../private/ball.sdf\"\nscene = ball(1)\n");
  EXPECT_EQ(ids_of(sdfc::compile_file(main)), std::vector<std::string>{"E0007"});
  sdfc::CompileOptions o{.name = main, .import_dirs = {(dir.path / "scenes").string()}};
  EXPECT_EQ(ids_of(sdfc::compile(read_file(main), o)), std::vector<std::string>{"E0007"});
}

// compile(text) reads no folder of its own: not the working directory's, not
// its name's; only import_dirs.
TEST(Api, TextImportsOnlyFromImportDirs) {
  TempDir dir("text");
  write_file(dir.path / "ball.sdf", "fn ball(r) = sphere(r)\n");
  fs::path cwd = fs::current_path();
  fs::current_path(dir.path);
  const char* text = "import \"ball.sdf\"\nscene = ball(1)\n";
  sdfc::Compiled plain = sdfc::compile(text, {.imports = sdfc::Imports::Anywhere});
  sdfc::Compiled named = sdfc::compile(text, {.name = (dir.path / "main.sdf").string(), .imports = sdfc::Imports::Anywhere});
  fs::current_path(cwd);
  EXPECT_EQ(ids_of(plain), std::vector<std::string>{"E0003"});
  EXPECT_EQ(ids_of(named), std::vector<std::string>{"E0003"});
  for (sdfc::Imports imports : {sdfc::Imports::Confined, sdfc::Imports::Anywhere})
    EXPECT_TRUE(sdfc::compile(text, {.import_dirs = {dir.path.string()}, .imports = imports}).ok());
  sdfc::Compiled nul = sdfc::compile(text, {.import_dirs = {dir.path.string() + std::string("\0/x", 3)}});
  ASSERT_EQ(nul.diagnostics.size(), 1u);
  EXPECT_NE(nul.diagnostics[0].message.find("NUL"), std::string::npos);
}

// A NUL byte cuts a path where the system reads it: such a path names no file.
TEST(Api, APathWithANulByteIsRefused) {
  TempDir dir("nul");
  write_file(dir.path / "scene.txt", "scene = sphere(1)\n");  // a scene at the path before the NUL
  for (const std::string& path : {(dir.path / "scene.txt").string() + std::string("\0.sdf", 5),
                                  std::string("/etc/passwd\0.sdf", 16)}) {
    sdfc::Compiled c = sdfc::compile_file(path);
    EXPECT_FALSE(c.ok());
    ASSERT_EQ(c.diagnostics.size(), 1u);
    EXPECT_EQ(c.diagnostics[0].id, "");
    EXPECT_NE(c.diagnostics[0].message.find("NUL byte"), std::string::npos) << c.diagnostics[0].message;
    EXPECT_EQ(c.diagnostics[0].rendered.find('\0'), std::string::npos);
  }
  EXPECT_TRUE(sdfc::compile_file((dir.path / "scene.txt").string()).ok());
}

// An imported file that is not a scene is named, not quoted (a shadow file's
// password field was printed before).
TEST(Api, AnImportThatIsNotASceneIsNotQuoted) {
  TempDir dir("quote");
  write_file(dir.path / "shadow", "root:$6$Kx9fQ2:19000:0:99999:7:::\n");
  write_file(dir.path / "main.sdf", "import \"shadow\"\nscene = sphere(1)\n");
  sdfc::Compiled c = sdfc::compile_file((dir.path / "main.sdf").string());
  ASSERT_EQ(ids_of(c), std::vector<std::string>{"E0008"});
  EXPECT_EQ(c.diagnostics[0].file, (dir.path / "main.sdf").string());
  EXPECT_EQ(c.diagnostics[0].rendered.find("Kx9fQ2"), std::string::npos) << c.diagnostics[0].rendered;
  EXPECT_NE(c.diagnostics[0].message.find((dir.path / "shadow").string() + ":1:"), std::string::npos) << c.diagnostics[0].message;
}

// Bit for bit the interpreter's values, float and double, on every example.
TEST(Api, EvaluateIsTheInterpreter) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<double> xyz(3 * 300);
  for (double& v : xyz) v = u(rng);
  std::vector<float> xyzf(xyz.begin(), xyz.end());
  std::vector<fs::path> files = files_under(source_dir() + "/examples", ".sdf");
  EXPECT_GE(files.size(), 15u);
  for (const fs::path& file : files) {
    sdfc::Compiled c = sdfc::compile_file(file.string());
    ASSERT_TRUE(c.ok()) << file;
    CompileOptions options;
    options.imports.reader = read_import;
    Compilation inner = compile(file.string(), read_file(file), options);
    ASSERT_TRUE(inner.scene) << file;
    Tape tape = make_tape(inner.scene->ir, inner.scene->distance());
    Evaluator<float> ef(tape);
    Evaluator<double> ed(tape);
    ef.set_params(inner.scene->param_defaults());
    ed.set_params(inner.scene->param_defaults());
    std::vector<float> df(300);
    std::vector<double> dd(300);
    ASSERT_TRUE(sdfc::evaluate(*c.scene, xyzf.data(), 300, df.data()).ok());
    ASSERT_TRUE(sdfc::evaluate(*c.scene, xyz.data(), 300, dd.data()).ok());
    for (size_t i = 0; i < 300; ++i) {
      float wf = ef.eval_one(xyzf[3 * i], xyzf[3 * i + 1], xyzf[3 * i + 2]);
      double wd = ed.eval_one(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      ASSERT_TRUE(df[i] == wf || (std::isnan(df[i]) && std::isnan(wf))) << file << " point " << i;
      ASSERT_TRUE(dd[i] == wd || (std::isnan(dd[i]) && std::isnan(wd))) << file << " point " << i;
    }
  }
}

TEST(Api, EvaluateTakesTimeAndParamsAndRejectsBadOnes) {
  sdfc::Compiled c = sdfc::compile("param r = 1.0 in [0.5, 2.0]\nscene = sphere(r + 0.5 * t)\n");
  ASSERT_TRUE(c.ok());
  double at[3] = {3, 0, 0}, d = 0;
  ASSERT_TRUE(sdfc::evaluate(*c.scene, at, 1, &d, {.time = 2, .params = {{"r", 1.5}}}).ok());
  EXPECT_EQ(d, 0.5);
  sdfc::Status s = sdfc::evaluate(*c.scene, at, 1, &d, {.time = 0, .params = {{"radius", 1.0}}});
  EXPECT_NE(s.error.find("no param 'radius'"), std::string::npos) << s.error;
  s = sdfc::evaluate(*c.scene, at, 1, &d, {.time = 0, .params = {{"r", 3.0}}});
  EXPECT_NE(s.error.find("out of its range"), std::string::npos) << s.error;
  s = sdfc::evaluate(*c.scene, at, 1, &d, {.time = NAN});
  EXPECT_NE(s.error.find("time"), std::string::npos) << s.error;
  EXPECT_TRUE(sdfc::evaluate(*c.scene, at, 0, &d).ok());  // no points: nothing to do
}

// gl330 is `sdfc glsl`'s output, byte for byte; every other target by name
// emits the shader `sdfc glsl --target NAME` writes, each its own.
TEST(Api, EmitsTheGlslCommandsShader) {
  TempDir dir("emit");
  write_file(dir.path / "field.sdf", read_file(source_dir() + "/examples/field.sdf"));
  sdfc::Compiled c = sdfc::compile_file((dir.path / "field.sdf").string());
  ASSERT_TRUE(c.ok());
  sdfc::Shader sh = sdfc::emit(*c.scene, sdfc::Target::Gl330);
  ASSERT_TRUE(sh.ok()) << sh.error;
  std::string cli;
  ASSERT_EQ(run_sdfc("glsl " + (dir.path / "field.sdf").string(), &cli), 0);
  EXPECT_EQ(sh.source, cli);
  EXPECT_EQ(sh.stage, "fragment");
  EXPECT_FALSE(sh.uniforms.empty());
  for (const char* name : {"gl330", "shadertoy", "webgl2", "vulkan", "library"}) {
    std::optional<sdfc::Target> t = sdfc::parse_target(name);
    ASSERT_TRUE(t) << name;
    EXPECT_STREQ(sdfc::target_name(*t), name);
    sdfc::Shader s = sdfc::emit(*c.scene, name);
    ASSERT_TRUE(s.ok()) << name << ": " << s.error;
    std::string cli_target;
    ASSERT_EQ(run_sdfc("glsl --target " + std::string(name) + " " + (dir.path / "field.sdf").string(), &cli_target), 0);
    EXPECT_EQ(s.source, cli_target) << name;
    EXPECT_TRUE(*t == sdfc::Target::Gl330 || s.source != sh.source) << name << " is gl330's text";
  }
  sdfc::Shader bad = sdfc::emit(*c.scene, "metal");
  EXPECT_NE(bad.error.find("unknown target 'metal'"), std::string::npos) << bad.error;
}

// The CPU renderer's image is `sdfc render --backend cpu`'s.
TEST(Api, RendersOnTheCpuAsTheRenderCommandDoes) {
  TempDir dir("cpu");
  write_file(dir.path / "sphere.sdf", kSphere);
  sdfc::Compiled c = sdfc::compile(kSphere);
  ASSERT_TRUE(c.ok());
  sdfc::Image img = sdfc::render(*c.scene, {.width = 64, .height = 48, .backend = sdfc::Backend::Cpu});
  ASSERT_TRUE(img.ok()) << img.error;
  EXPECT_EQ(img.backend, "cpu");
  ASSERT_EQ(img.rgba.size(), 64u * 48 * 4);
  ASSERT_EQ(run_sdfc("render --backend cpu --size 64x48 " + (dir.path / "sphere.sdf").string() + " -o " +
                     (dir.path / "cli.png").string()),
            0);
  Image cli = read_png(dir.path / "cli.png").value_or(Image{});
  EXPECT_EQ(rgb_differences(img.rgba, cli.rgba), 0u);
  EXPECT_GT(unlike_corner(img.rgba), img.rgba.size() / 4 / 10);
}

// One owner for the frame: the library's render and `sdfc render` draw
// the same pixels on every example, on GL and on the CPU, the scenes
// stepped by bounds (monster, hall, twisted_column) and framed ones too.
TEST(ApiGpuSlow, RendersEveryExampleAsTheRenderCommandDoes) {
  TempDir dir("examples");
  for (const fs::path& f : files_under(fs::path(source_dir()) / "examples", ".sdf")) {
    sdfc::Compiled c = sdfc::compile(read_file(f));
    ASSERT_TRUE(c.ok()) << f;
    for (auto [backend, flag] : {std::pair{sdfc::Backend::Auto, "auto"}, std::pair{sdfc::Backend::Cpu, "cpu"}}) {
      if (backend == sdfc::Backend::Cpu && f.stem() != "twisted_column" && f.stem() != "monster") continue;  // the CPU is slow
      sdfc::Image img = sdfc::render(*c.scene, {.width = 64, .height = 36, .backend = backend});
      ASSERT_TRUE(img.ok()) << f << ": " << img.error;
      fs::path png = dir.path / (f.stem().string() + "_" + flag + ".png");
      ASSERT_EQ(run_sdfc(std::string("render --backend ") + flag + " --size 64x36 " + f.string() + " -o " + png.string()), 0) << f;
      EXPECT_EQ(rgb_differences(img.rgba, read_png(png).value_or(Image{}).rgba), 0u) << f << " on " << flag;
    }
  }
}

TEST(Api, RenderRejectsBadSizesAndParams) {
  sdfc::Compiled c = sdfc::compile(kSphere);
  ASSERT_TRUE(c.ok());
  sdfc::Image img = sdfc::render(*c.scene, {.width = 0, .height = 48, .backend = sdfc::Backend::Cpu});
  EXPECT_NE(img.error.find("out of range"), std::string::npos) << img.error;
  img = sdfc::render(*c.scene, {.width = 20000, .height = 20000, .backend = sdfc::Backend::Cpu});
  EXPECT_NE(img.error.find("out of range"), std::string::npos) << img.error;
  img = sdfc::render(*c.scene, {.width = 8, .height = 8, .backend = sdfc::Backend::Cpu, .frame = {.time = 0, .params = {{"radius", 9.0}}}});
  EXPECT_NE(img.error.find("out of its range"), std::string::npos) << img.error;
}

// Every symbol libsdfc exports is the public API's (namespace sdfc): none of
// the layers' sdf:: code, glslang or the standard library's instances.
TEST(Api, LibraryExportsOnlyThePublicApi) {
  if (!have("nm") || !have("c++filt")) GTEST_SKIP() << "binutils' nm is not installed";
  std::string out;
  ASSERT_EQ(shell("nm -D --defined-only " + std::string(SDFC_BUILD_DIR) + "/libsdfc.so | c++filt", &out), 0);
  size_t exported = 0;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::string name = line.substr(std::min(line.size(), size_t{19}));
    if (name.empty()) continue;
    bool api = name.rfind("sdfc::", 0) == 0 || name.find(" for sdfc::") != std::string::npos;
    EXPECT_TRUE(api) << line;
    exported += api;
  }
  EXPECT_GE(exported, 8u);  // compile, compile_file, evaluate x2, emit x2, render, Scene's members...
}

// ---- The installed package.

// This build tree installed into a fresh prefix.
struct Installed {
  TempDir prefix{"prefix"};
  std::string log;
  int rc = shell(std::string(SDFC_CMAKE) + " --install " + SDFC_BUILD_DIR + " --prefix " + prefix.path.string(), &log, true);
  fs::path operator/(const std::string& rel) const { return prefix.path / rel; }
};

TEST(Install, PutsTheBinaryLibraryHeadersManPageAndPackageFiles) {
  Installed p;
  ASSERT_EQ(p.rc, 0) << p.log;
  for (const char* f : {"bin/sdfc", "share/man/man1/sdfc.1", "lib/libsdfc.so", "lib/cmake/sdfc/sdfcConfig.cmake",
                        "lib/cmake/sdfc/sdfcConfigVersion.cmake", "lib/cmake/sdfc/sdfcTargets.cmake", "lib/pkgconfig/sdfc.pc"})
    EXPECT_TRUE(fs::exists(p / f)) << f << "\n" << p.log;
  std::string version;
  EXPECT_EQ(shell((p / "bin/sdfc").string() + " --version", &version), 0);
  EXPECT_NE(version.find(SDFC_VERSION), std::string::npos);
  // The headers: the source tree's, each including only the standard
  // library and its siblings.
  std::regex include(R"(#include\s*([<"])([^>"]+)[>"])");
  size_t headers = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(source_dir() + "/api/include/sdfc")) {
    fs::path installed = p / ("include/sdfc/" + e.path().filename().string());
    ASSERT_TRUE(fs::exists(installed)) << installed;
    std::string text = read_file(installed);
    EXPECT_EQ(text, read_file(e.path()));
    for (std::sregex_iterator m(text.begin(), text.end(), include), end; m != end; ++m) {
      std::string name = (*m)[2];
      bool sibling = name.rfind("sdfc/", 0) == 0 && fs::exists(p / ("include/" + name));
      bool standard = (*m)[1] == "<" && name.find('.') == std::string::npos;
      EXPECT_TRUE(sibling || standard) << installed << " includes " << name;
    }
    ++headers;
  }
  EXPECT_GE(headers, 5u);
}

// The embed example's output against the sdfc command on the same files.
void check_embed_output(const std::string& out, const fs::path& dir, bool gl) {
  std::string cli, err;
  std::string sphere = (dir / "sphere.sdf").string();
  ASSERT_EQ(run_sdfc("eval " + sphere + " --at 2,0,0 --at 0,3,0", &cli), 0);
  float f0 = 0, f1 = 0;
  ASSERT_EQ(std::sscanf(cli.c_str(), "%f %f", &f0, &f1), 2) << cli;
  char want[200];
  std::snprintf(want, sizeof want, "distance float %.9g %.9g\n", f0, f1);
  EXPECT_NE(out.find(want), std::string::npos) << out << "\nwant: " << want;
  ASSERT_EQ(run_sdfc("eval " + sphere + " --double --set radius=1.5 --at 2,0,0 --at 0,3,0", &cli), 0);
  double d0 = 0, d1 = 0;
  ASSERT_EQ(std::sscanf(cli.c_str(), "%lf %lf", &d0, &d1), 2) << cli;
  std::snprintf(want, sizeof want, "distance radius=1.5 %.17g %.17g\n", d0, d1);
  EXPECT_NE(out.find(want), std::string::npos) << out << "\nwant: " << want;
  // The broken scene's first error: its id and place as `sdfc check` says them.
  EXPECT_EQ(run_sdfc("check broken.sdf", nullptr, &err, "cd " + dir.string() + " &&"), 1);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex(R"(broken\.sdf:(\d+):(\d+): error\[(E\d{4})\])"))) << err;
  std::string diag = "diagnostic " + m[3].str() + " broken.sdf:" + m[1].str() + ":" + m[2].str() + " ";
  EXPECT_NE(out.find(diag), std::string::npos) << out << "\nwant: " << diag;
  EXPECT_EQ(m[1].str(), "2");
  // The shader: glslang accepts it, and it is `sdfc glsl`'s.
  std::string frag = read_file(dir / "sphere.frag");
  EXPECT_TRUE(validate_glsl(frag, ShaderStage::Fragment).ok);
  ASSERT_EQ(run_sdfc("glsl " + sphere, &cli), 0);
  EXPECT_EQ(frag, cli);
  if (have("glslangValidator")) {
    EXPECT_EQ(shell("glslangValidator -S frag " + (dir / "sphere.frag").string() + " >/dev/null"), 0);
  }
  // The image: its size, something hit, and `sdfc render`'s pixels.
  Image ppm = read_ppm(dir / "sphere.ppm");
  ASSERT_EQ(ppm.width, 64);
  ASSERT_EQ(ppm.height, 48);
  EXPECT_GT(unlike_corner(ppm.rgba), size_t{64 * 48 / 10});
  std::string backend = gl ? "" : " --backend cpu";
  ASSERT_EQ(run_sdfc("render --size 64x48" + backend + " " + sphere + " -o " + (dir / "cli.png").string()), 0);
  EXPECT_EQ(rgb_differences(ppm.rgba, read_png(dir / "cli.png").value_or(Image{}).rgba), 0u);
  EXPECT_NE(out.find(gl ? "image 64x48 by EGL" : "image 64x48 by cpu"), std::string::npos) << out;
}

// examples/embed configured with the installed package, built and run (it
// renders with GL: "Gpu" in the name).
TEST(InstallGpu, EmbedExampleBuildsAgainstTheInstalledPackage) {
  Installed p;
  ASSERT_EQ(p.rc, 0) << p.log;
  TempDir build("embed");
  std::string log, cmake = SDFC_CMAKE;
  ASSERT_EQ(shell(cmake + " -S " + source_dir() + "/examples/embed -B " + build.path.string() + " -DCMAKE_PREFIX_PATH=" +
                      p.prefix.path.string() + " -DCMAKE_CXX_COMPILER=" + SDFC_CXX_COMPILER + " -DCMAKE_BUILD_TYPE=Release",
                  &log, true),
            0)
      << log;
  ASSERT_EQ(shell(cmake + " --build " + build.path.string(), &log, true), 0) << log;
  fs::path out_dir = build.path / "out";
  fs::create_directories(out_dir);
  std::string out;
  ASSERT_EQ(shell((build.path / "embed").string() + " " + out_dir.string(), &out), 0) << out;
  check_embed_output(out, out_dir, true);
}

// The same program built with `c++ $(pkg-config --cflags --libs sdfc)`,
// rendering on the CPU.
TEST(Install, PkgConfigBuildsTheEmbedExample) {
  if (!have("pkg-config")) GTEST_SKIP() << "pkg-config is not installed (setup.sh installs it)";
  Installed p;
  ASSERT_EQ(p.rc, 0) << p.log;
  TempDir build("pc");
  std::string env = "PKG_CONFIG_PATH=" + (p / "lib/pkgconfig").string() + " ", log;
  ASSERT_EQ(shell(env + "pkg-config --modversion sdfc", &log), 0);
  EXPECT_EQ(log, std::string(SDFC_VERSION) + "\n");
  std::string compile = std::string(SDFC_CXX_COMPILER) + " -std=c++20 -O1 " + source_dir() + "/examples/embed/main.cpp -o " +
                        (build.path / "embed").string() + " $(" + env + "pkg-config --cflags --libs sdfc)";
  ASSERT_EQ(shell(compile, &log, true), 0) << compile << "\n" << log;
  fs::path out_dir = build.path / "out";
  fs::create_directories(out_dir);
  std::string out;
  ASSERT_EQ(shell("LD_LIBRARY_PATH=" + (p / "lib").string() + " " + (build.path / "embed").string() + " " + out_dir.string() + " cpu", &out), 0)
      << out;
  check_embed_output(out, out_dir, false);
}

// roff text as a reader sees it: the escapes of hyphens and backslashes undone.
std::string unroff(std::string text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\\' && i + 1 < text.size() && text[i + 1] == '-') continue;
    if (text.compare(i, 2, "\\f") == 0 && i + 2 < text.size()) {
      i += 2;
      continue;
    }
    out += text[i];
  }
  return out;
}

// Every option name --help lists (-o, --output) for the app and each command.
std::vector<std::pair<std::string, std::string>> help_options() {
  std::vector<std::pair<std::string, std::string>> all;
  std::string top;
  EXPECT_EQ(run_sdfc("--help", &top), 0);
  std::vector<std::string> commands = {""};
  std::smatch m;
  std::regex command(R"(\n  ([a-z]+)  )");
  for (auto it = top.cbegin(); std::regex_search(it, top.cend(), m, command); it = m[0].second) commands.push_back(m[1]);
  EXPECT_GE(commands.size(), 12u) << top;
  std::regex option(R"(\n  (-{1,2}[A-Za-z][\w-]*(?:,-{1,2}[A-Za-z][\w-]*)*))");
  for (const std::string& cmd : commands) {
    std::string help;
    EXPECT_EQ(run_sdfc(cmd + " --help", &help), 0) << cmd;
    for (auto it = help.cbegin(); std::regex_search(it, help.cend(), m, option); it = m[0].second) {
      std::stringstream names(m[1].str());
      for (std::string n; std::getline(names, n, ',');) all.push_back({cmd, n});
    }
  }
  return all;
}

// The man page lists every command and every option --help lists, in the
// section of its command, and renders with groff where it is installed
// (without a warning, all of them on; -P-cbou: plain text, no overstrikes).
TEST(Install, ManPageListsEveryOptionOfHelp) {
  std::string page = read_file(std::string(SDFC_BUILD_DIR) + "/sdfc.1"), generated;
  ASSERT_EQ(run_sdfc("man", &generated), 0);
  EXPECT_EQ(page, generated);  // the build's page is the binary's
  ASSERT_EQ(page.rfind(".\\\"", 0), 0u);
  for (const char* macro : {"\n.TH SDFC 1 ", "\n.SH NAME\n", "\n.SH SYNOPSIS\n", "\n.SH COMMANDS\n", "\n.SH EXIT STATUS\n"})
    EXPECT_NE(page.find(macro), std::string::npos) << macro;
  std::string text = unroff(page);
  auto options = help_options();
  EXPECT_GE(options.size(), 80u);
  for (const auto& [cmd, name] : options) {
    size_t section = cmd.empty() ? text.find("\n.SH OPTIONS\n") : text.find("\n.SS \"" + cmd + "\"\n");
    ASSERT_NE(section, std::string::npos) << "no section for '" << cmd << "'";
    size_t end = text.find("\n.S", section + 4);
    std::string body = text.substr(section, end - section);
    EXPECT_NE(body.find(name), std::string::npos) << cmd << " " << name;
  }
  EXPECT_NE(text.find("the .sdf file"), std::string::npos);  // help texts too
  EXPECT_NE(text.find("(default: 1280x720)"), std::string::npos);  // and defaults
  // No line of text starts with a control character by accident.
  std::istringstream lines(page);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && (line[0] == '.' || line[0] == '\'')) {
      EXPECT_TRUE(std::regex_match(line, std::regex(R"(\.(\\"|TH|SH|SS|TP|PP|br)( .*)?)"))) << line;
    }
  if (!have("groff")) return;
  TempDir dir("man");
  write_file(dir.path / "sdfc.1", page);
  std::string out, err;
  ASSERT_EQ(shell("groff -man -Tutf8 -P-cbou -ww " + (dir.path / "sdfc.1").string() + " 2>" + (dir.path / "err").string(), &out), 0);
  EXPECT_EQ(read_file(dir.path / "err"), "");
  EXPECT_NE(out.find("COMMANDS"), std::string::npos);
  EXPECT_NE(out.find("--shader-budget"), std::string::npos);
}

// The man page describes every view of render's --view and every target of
// glsl's --target as their tables do (render/views.def, targets.def),
// in the section of its command.
TEST(Install, ManPageDescribesEveryViewAndTarget) {
  std::string page;
  ASSERT_EQ(run_sdfc("man", &page), 0);
  std::string text = unroff(page);
  auto section = [&text](const std::string& cmd) {
    size_t at = text.find("\n.SS \"" + cmd + "\"\n");
    EXPECT_NE(at, std::string::npos) << cmd;
    return at == std::string::npos ? std::string() : text.substr(at, text.find("\n.SS", at + 4) - at);
  };
  std::string render_section = section("render"), glsl_section = section("glsl");
  for (const render::ViewInfo& v : render::kViews)
    EXPECT_NE(render_section.find(std::string(v.name) + " (" + v.description + ")"), std::string::npos) << v.name;
  for (const render::TargetInfo& t : render::kTargets)
    EXPECT_NE(glsl_section.find(std::string(t.name) + " (" + t.description + ")"), std::string::npos) << t.name;
}

}  // namespace
}  // namespace sdf::test
