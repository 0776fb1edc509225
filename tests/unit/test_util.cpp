#include "test_util.h"

#include "gl_draw.h"
#include "shader.h"

#include <gtest/gtest.h>
#include <png.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tape.h"

namespace sdf::test {

double children_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string source_dir() { return SDFC_SOURCE_DIR; }

std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

TempDir::TempDir(const std::string& tag) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "sdfc_" + (tag.empty() ? std::string() : tag + "_") + std::to_string(::getpid());
  if (t) name += std::string("_") + t->test_suite_name() + "_" + t->name();
  std::replace(name.begin(), name.end(), '/', '_');  // a parameterized test's name
  path = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
}

TempDir::~TempDir() {
  std::error_code ec;  // a destructor does not throw
  std::filesystem::remove_all(path, ec);
}

std::vector<std::string> TempDir::names() const {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(path)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<Image> read_png(const std::filesystem::path& p) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, p.c_str())) return std::nullopt;
  png.format = PNG_FORMAT_RGBA;
  Image img{.width = static_cast<int>(png.width), .height = static_cast<int>(png.height), .rgba = {}};
  img.rgba.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgba.data(), 0, nullptr)) return std::nullopt;
  return img;
}

std::vector<std::filesystem::path> files_under(const std::filesystem::path& dir, const std::string& ext) {
  std::vector<std::filesystem::path> out;
  for (auto it = std::filesystem::recursive_directory_iterator(dir); it != decltype(it)(); ++it) {
    if (it->is_directory() && it->path().filename() == "lib") it.disable_recursion_pending();  // libraries
    else if (it->is_regular_file() && it->path().extension() == ext) out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

Compilation compile_ok(const std::string& text, const std::string& name) {
  Compilation c = compile(name, text);
  for (const Diagnostic& d : c.diags.all())
    if (d.severity() == Severity::Error) ADD_FAILURE() << render_diagnostic(*c.source, d, false);
  EXPECT_TRUE(c.scene.has_value()) << text;
  return c;
}

std::vector<std::string> diag_codes(const Compilation& c) {
  std::vector<std::string> out;
  for (const Diagnostic& d : c.diags.all()) out.push_back(diag_info(d.id).code);
  return out;
}

double eval_at(const Scene& s, double x, double y, double z, bool use_double, double time) {
  Tape tape = make_tape(s.ir, s.distance());
  if (use_double) {
    Evaluator<double> ev(tape);
    ev.set_time(time);
    ev.set_params(s.param_defaults());
    return ev.eval_one(x, y, z);
  }
  Evaluator<float> ev(tape);
  ev.set_time(time);
  ev.set_params(s.param_defaults());
  return ev.eval_one(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
}

std::vector<double> root_at(const Scene& s, const std::string& name, double x, double y, double z, double t,
                            std::vector<std::pair<size_t, double>> params) {
  const Root* r = s.find_root(name);
  EXPECT_NE(r, nullptr) << name;
  if (!r) return {};
  Tape tape = make_tape(s.ir, std::vector<NodeId>(r->nodes.begin(), r->nodes.begin() + r->size()));
  Evaluator<double> ev(tape);
  ev.set_params(s.param_defaults());
  for (auto [i, v] : params) ev.set_param(i, v);
  ev.set_time(t);
  double out[3] = {0, 0, 0};
  double* outs[3] = {&out[0], &out[1], &out[2]};
  ev.eval_all(&x, &y, &z, 1, outs);
  return std::vector<double>(out, out + r->size());
}

int run_sdfc(const std::string& args, std::string* out, std::string* err, const std::string& env) {
  std::string err_path = std::filesystem::temp_directory_path() / ("sdfc_err_" + std::to_string(::getpid()));
  std::string cmd = (env.empty() ? "" : env + " ") + std::string(SDFC_BINARY) + " " + args + " 2>" + err_path;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) text.append(buf, n);
  int status = ::pclose(pipe);
  if (out) *out = text;
  if (err) *err = read_file(err_path);
  std::filesystem::remove(err_path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

GlslShader render_shader(const Scene& s, const std::string& name) {
  return emit_fragment(s, render::march_main({}, s), {.scene_name = name});
}

GlslShader probe_shader(const Scene& s, bool gradient) { return emit_fragment(s, gl::probe_main(gradient)); }

std::vector<UniformValue> default_uniforms(const Scene& s, const GlslShader& shader, double time) {
  FrameInputs in{.time = time};
  in.params = s.param_defaults();
  render::RenderSettings settings;
  in.setting = [settings](const UniformDecl& d) { return render::setting_value(settings, d); };
  return host_uniforms(shader.interface, s, in);
}

}  // namespace sdf::test
