// Helpers shared by the tests: reading files, compiling scenes, evaluating.
#pragma once
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <optional>

#include "compile.h"
#include "glsl.h"
#include "host_uniforms.h"
#include "image.h"
#include "interp.h"

namespace sdf::test {

// Time bounds in tests are set for the release build; under AddressSanitizer
// everything runs several times slower, and `ulimit -v` cannot be used (its
// shadow memory needs terabytes of address space).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
inline constexpr double kSlowdown = 5;
#else
inline constexpr bool kSanitized = false;
inline constexpr double kSlowdown = 1;
#endif

std::string source_dir();
std::string read_file(const std::filesystem::path& p);
void write_file(const std::filesystem::path& p, const std::string& text);
// A fresh folder of the test's own under the temp dir, named by the tag,
// the process id and the running test's name; it is made empty at the
// start and removed, with everything in it, at the end of its scope.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag = "");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  // The path of a file in it, as text.
  std::string operator/(const std::string& name) const { return (path / name).string(); }
  // The names of the files and folders in it, sorted.
  std::vector<std::string> names() const;
};

// The RGBA8 pixels of a PNG file (libpng's simplified API); nullopt when
// the file cannot be read as a PNG.
std::optional<Image> read_png(const std::filesystem::path& p);

// All files under dir (recursively) with the extension, sorted; not those in a
// folder named lib (libraries that scenes import: examples/lib, tests/lang/*/lib).
std::vector<std::filesystem::path> files_under(const std::filesystem::path& dir, const std::string& ext);

// Compiles text; the test fails (and returns an empty scene) on any error.
Compilation compile_ok(const std::string& text, const std::string& name = "test.sdf");
// The ids of all diagnostics, e.g. {"E0301", "W0002"}.
std::vector<std::string> diag_codes(const Compilation& c);

// Distance at one point, in float or double, with params at their defaults.
double eval_at(const Scene& s, double x, double y, double z, bool use_double, double time = 0);
// Every component of the root named at one point, in double, at time t,
// with params i set to values (the rest at their defaults).
std::vector<double> root_at(const Scene& s, const std::string& name, double x = 0, double y = 0, double z = 0,
                            double t = 0, std::vector<std::pair<size_t, double>> params = {});

// The shaders the tests draw: the renderer's at its default settings, the
// GL runtime's probe.
GlslShader render_shader(const Scene& s, const std::string& name = "scene");
GlslShader probe_shader(const Scene& s, bool gradient = false);
// The host's uniform values with params at their defaults and the default
// render settings.
std::vector<UniformValue> default_uniforms(const Scene& s, const GlslShader& shader, double time = 0);

// CPU seconds used so far by the finished child processes (those waited for,
// and theirs): what tests bound instead of wall time, which a loaded machine
// stretches.
double children_cpu_seconds();

// Runs the sdfc binary with arguments (shell-quoted by the caller) and
// captures stdout; returns the exit status.
// env, when given, is prefixed to the command: "NAME=value ...".
int run_sdfc(const std::string& args, std::string* out = nullptr, std::string* err = nullptr, const std::string& env = "");

// A random tree over every op of the table, of at most `depth` levels; each
// leaf (and, with a chance of one in six, an inner node) from `leaf`. For the
// tests that sample what the IR claims (ranges, Lipschitz bounds).
inline NodeId random_op_tree(Ir& ir, std::mt19937& rng, int depth, const std::function<NodeId(Ir&, std::mt19937&)>& leaf) {
  std::uniform_int_distribution<int> stop(0, 5), pick(0, kOpCount - 1);
  if (depth == 0 || stop(rng) == 0) return leaf(ir, rng);
  Op op;
  do op = static_cast<Op>(pick(rng));
  while (op_info(op).leaf);
  NodeId a = random_op_tree(ir, rng, depth - 1, leaf);
  NodeId b = op_info(op).arity > 1 ? random_op_tree(ir, rng, depth - 1, leaf) : 0;
  NodeId c = op_info(op).arity > 2 ? random_op_tree(ir, rng, depth - 1, leaf) : 0;
  return ir.make(op, a, b, c);
}

}  // namespace sdf::test
