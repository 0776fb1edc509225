// The interpreter's builds of its batch loop (portable x86-64, AVX2 and
// AVX-512, chosen at run time; see interp_kernel.h) give the same bits: every
// op of the table and every example scene, on ordinary and awkward points, in
// float and double. A build the CPU cannot run is left out and said so; with
// neither AVX2 nor AVX-512 these tests skip.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include "ir.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

#define REQUIRE_AVX2()                                                                          \
  if (!isa_supported(Isa::Avx2)) GTEST_SKIP() << "this CPU has no AVX2 (x86-64-v3): only the " \
                                                 "portable build runs, nothing to compare"

// Awkward operands: zeros, signs, huge, tiny (float and double denormals),
// infinities, NaN, integers near float's 2^24, and ordinary values.
const double kAwkward[] = {0.0,     -0.0,      1.0,     -1.0,     0.5,      -2.5,    3.0,     100.0,
                           1e30,    -1e30,     1e-40,   -1e-39,   1e-310,   1.2e-38, 3.4e38,  -3.4e38,
                           INFINITY, -INFINITY, NAN,    -NAN,     0.1,      7.25,    -0.75,   16777217.0,
                           -3.3e5,  3.14159265, 1e-7,   -123.456, 1e300};

// Deterministic values over many magnitudes (an LCG; no libc rand).
std::vector<double> spread(size_t n, uint64_t seed) {
  std::vector<double> v(n);
  for (double& x : v) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    double mantissa = double(seed >> 11) / double(1ull << 53) * 2 - 1;
    int exponent = int((seed >> 3) % 41) - 20;
    x = std::ldexp(mantissa, exponent);
  }
  return v;
}

template <class T>
bool same_bits(T a, T b) {
  using U = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
  return std::bit_cast<U>(a) == std::bit_cast<U>(b);
}

template <class T>
void expect_same_bits_on(const Tape& tape, const std::vector<std::array<double, 3>>& points, const std::string& what,
                         const std::vector<double>& params, Isa simd) {
  std::vector<T> x, y, z;
  for (auto [a, b, c] : points) x.push_back(T(a)), y.push_back(T(b)), z.push_back(T(c));
  size_t n = points.size(), k = tape.results.size();
  std::vector<std::vector<T>> out[2];
  for (int build = 0; build < 2; ++build) {
    Evaluator<T> ev(tape);
    ev.set_isa(build == 0 ? Isa::Portable : simd);
    ASSERT_EQ(ev.isa(), build == 0 ? Isa::Portable : simd);
    for (size_t i = 0; i < params.size(); ++i) ev.set_param(i, params[i]);
    ev.set_time(1.25);
    out[build].assign(k, std::vector<T>(n));
    std::vector<T*> outs;
    for (auto& o : out[build]) outs.push_back(o.data());
    ev.eval_all(x.data(), y.data(), z.data(), n, outs.data());
  }
  int reported = 0;
  size_t differing = 0;
  for (size_t r = 0; r < k; ++r)
    for (size_t i = 0; i < n; ++i) {
      if (same_bits(out[0][r][i], out[1][r][i])) continue;
      ++differing;
      if (reported++ < 5)
        ADD_FAILURE() << what << " result " << r << " at (" << x[i] << ", " << y[i] << ", " << z[i]
                      << "): portable " << out[0][r][i] << ", " << isa_name(simd) << " " << out[1][r][i];
    }
  EXPECT_EQ(differing, 0u) << what << " on " << isa_name(simd) << ": " << differing << " of " << n * k
                           << " values differ";
}

// The SIMD builds this CPU runs, beside Portable.
std::vector<Isa> simd_builds() {
  std::vector<Isa> v;
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (isa_supported(isa)) v.push_back(isa);
    else std::printf("this CPU cannot run the %s build: not compared\n", isa_name(isa));
  return v;
}

// Evaluates every result of the tape at the points on Portable and on each
// SIMD build and reports each point whose bits differ (the first few in
// detail).
template <class T>
void expect_same_bits(const Tape& tape, const std::vector<std::array<double, 3>>& points, const std::string& what,
                      const std::vector<double>& params = {}) {
  for (Isa isa : simd_builds()) expect_same_bits_on<T>(tape, points, what, params, isa);
}

// One op with its operands as inputs x, y, z.
Tape op_tape(Op op) {
  Ir ir;
  const Op leaves[3] = {Op::X, Op::Y, Op::Z};
  NodeId args[3] = {0, 0, 0};
  for (int k = 0; k < op_info(op).arity; ++k) args[k] = ir.input(leaves[k]);
  std::vector<NodeId> roots{ir.make(op, args[0], args[1], args[2])};
  Ir small = ir.compact(roots);
  return make_tape(small, roots[0]);
}

// Every combination of awkward operands (for the op's arity), then spread
// values, and spread values scaled near the awkward ones.
std::vector<std::array<double, 3>> op_points(int arity) {
  std::vector<std::array<double, 3>> p;
  size_t m = std::size(kAwkward);
  for (size_t i = 0; i < m; ++i)
    for (size_t j = 0; j < (arity > 1 ? m : 1); ++j)
      for (size_t l = 0; l < (arity > 2 ? m : 1); ++l) p.push_back({kAwkward[i], kAwkward[j], kAwkward[l]});
  std::vector<double> s = spread(3 * 5000 + 1, 42);
  for (size_t i = 0; i + 2 < s.size(); i += 3) p.push_back({s[i], s[i + 1], s[i + 2]});
  return p;
}

TEST(InterpDispatch, EveryOpGivesTheSameBitsOnEveryBuild) {
  REQUIRE_AVX2();
  int ops = 0;
  for (int i = 0; i < kOpCount; ++i) {
    if (kOpInfo[i].leaf) continue;
    Op op = static_cast<Op>(i);
    Tape tape = op_tape(op);
    auto points = op_points(kOpInfo[i].arity);
    expect_same_bits<float>(tape, points, std::string(kOpInfo[i].name) + " (float)");
    expect_same_bits<double>(tape, points, std::string(kOpInfo[i].name) + " (double)");
    ++ops;
  }
  EXPECT_GT(ops, 20);
}

// A grid over the scene's usual extent, far points, and awkward points.
std::vector<std::array<double, 3>> scene_points() {
  std::vector<std::array<double, 3>> p;
  for (double x = -4; x <= 4; x += 0.37)
    for (double y = -4; y <= 4; y += 0.41)
      for (double z = -4; z <= 4; z += 0.43) p.push_back({x, y, z});
  for (double a : kAwkward) p.push_back({a, 0, 0}), p.push_back({0, a, 0}), p.push_back({0, 0, a}), p.push_back({a, a, a});
  std::vector<double> s = spread(3 * 2000, 7);
  for (size_t i = 0; i + 2 < s.size(); i += 3) p.push_back({s[i], s[i + 1], s[i + 2]});
  return p;
}

TEST(InterpDispatch, EveryExampleGivesTheSameBitsOnEveryBuild) {
  REQUIRE_AVX2();
  auto files = files_under(source_dir() + "/examples", ".sdf");
  ASSERT_GE(files.size(), 10u);
  auto points = scene_points();
  for (const auto& f : files) {
    Compilation c = compile_ok(read_file(f), f.filename().string());
    ASSERT_TRUE(c.scene) << f;
    Tape tape = make_tape(c.scene->ir, c.scene->root_nodes());
    std::vector<double> params = c.scene->param_defaults();
    expect_same_bits<float>(tape, points, f.filename().string() + " (float)", params);
    expect_same_bits<double>(tape, points, f.filename().string() + " (double)", params);
  }
}

TEST(InterpDispatch, ANewEvaluatorRunsTheDefaultBuild) {
  Tape tape = op_tape(Op::Add);
  Evaluator<float> ev(tape);
  EXPECT_EQ(ev.isa(), default_isa());
  EXPECT_TRUE(isa_supported(Isa::Portable));
  for (Isa isa : {Isa::Avx2, Isa::Avx512}) {
    if (!isa_supported(isa)) {
      EXPECT_THROW(ev.set_isa(isa), std::logic_error) << isa_name(isa);
    }
  }
  if (!isa_supported(Isa::Avx2)) {
    EXPECT_EQ(default_isa(), Isa::Portable);
  }
  if (isa_supported(Isa::Avx512)) {
    EXPECT_TRUE(isa_supported(Isa::Avx2));  // v4 includes v3
  }
  // The widest build, unless the environment rules it out (SDFC_NO_AVX2 or
  // SDFC_NO_AVX512 set when this process started).
  auto set = [](const char* v) { const char* e = std::getenv(v); return e && *e && std::string(e) != "0"; };
  Isa want = set("SDFC_NO_AVX2") ? Isa::Portable
             : isa_supported(Isa::Avx512) && !set("SDFC_NO_AVX512") ? Isa::Avx512
             : isa_supported(Isa::Avx2) ? Isa::Avx2 : Isa::Portable;
  EXPECT_EQ(default_isa(), want);
}

// The environment's switches reach a new process: sdfc eval gives the same
// output with each build forced, and the build it picks is the one asked for
// (measured by the child's own test binary, --gtest_filter on the test above).
TEST(InterpDispatch, TheEnvironmentChoosesTheBuildInANewProcess) {
  std::string scene = source_dir() + "/examples/monster.sdf", base, out;
  ASSERT_EQ(run_sdfc("eval " + scene + " --at 0.1,0.2,0.3 1,1,1 -2,0.5,3", &base), 0);
  for (const char* env : {"SDFC_NO_AVX2=1", "SDFC_NO_AVX512=1", "SDFC_NO_AVX512=0"}) {
    ASSERT_EQ(run_sdfc("eval " + scene + " --at 0.1,0.2,0.3 1,1,1 -2,0.5,3", &out, nullptr, env), 0) << env;
    EXPECT_EQ(out, base) << env;
  }
  std::string self = "/proc/" + std::to_string(::getpid()) + "/exe";
  for (const char* env : {"SDFC_NO_AVX2=1", "SDFC_NO_AVX512=1"}) {
    std::string cmd = std::string(env) + " " + std::filesystem::read_symlink(self).string() +
                      " --gtest_filter=InterpDispatch.ANewEvaluatorRunsTheDefaultBuild >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << env;
  }
}

// The AVX2 and AVX-512 objects must define no weak (vague-linkage) symbols
// outside their own namespaces sdf::avx2 and sdf::avx512: an out-of-line copy
// of a shared inline helper (ops.h, <cmath>) compiled for AVX2 could be the
// copy the linker keeps for the portable code too, which would then fault on
// a CPU without AVX2.
void expect_no_shared_weak_symbols(const std::string& file, const std::string& own_prefix) {
  std::filesystem::path obj =
      std::filesystem::path(SDFC_BINARY).parent_path() / ("CMakeFiles/sdfc_compiler.dir/compiler/" + file);
  ASSERT_TRUE(std::filesystem::exists(obj)) << obj;
  std::string cmd = "nm --defined-only " + obj.string() + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_TRUE(pipe);
  std::string text;
  char buf[4096];
  while (size_t got = fread(buf, 1, sizeof buf, pipe)) text.append(buf, got);
  ASSERT_EQ(pclose(pipe), 0) << text;
  int defined = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    std::string line = text.substr(pos, eol - pos);
    pos = eol == std::string::npos ? text.size() : eol + 1;
    if (line.size() < 19) continue;
    char kind = line[17];
    bool own = line.compare(19, own_prefix.size(), own_prefix) == 0;
    EXPECT_TRUE(own || (kind != 'W' && kind != 'V' && kind != 'u')) << "shared weak symbol in " << file << ": " << line;
    defined += own;
  }
  EXPECT_GE(defined, 2) << text;  // run_code<float> and run_code<double>
}

TEST(InterpDispatch, TheSimdObjectsDefineNoSharedWeakSymbols) {
  REQUIRE_AVX2();
  expect_no_shared_weak_symbols("interp_avx2.cpp.o", "_ZN3sdf4avx2");
  expect_no_shared_weak_symbols("interp_avx512.cpp.o", "_ZN3sdf6avx512");
}

}  // namespace
}  // namespace sdf::test
