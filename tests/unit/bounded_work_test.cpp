// Bounded work: inputs built to make the checker or the reader do exponential
// or endless work finish at once, or stop with a located error naming the
// limit. Each case is timed: the bound is the point, not only the answer.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <ctime>

#include "test_util.h"

namespace sdf::test {
namespace {

// In-process checks are timed in this process's CPU time: steadier than wall
// time when other tests run beside this one (ctest -j2 on two cores).
double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
double cpu_since(double t0) { return cpu_now() - t0; }

// fn f0(x) = x; fn fK(x) = fK-1(ARG) + fK-1(ARG): 2^levels calls unmemoised.
std::string doubling_chain(int levels, const std::string& arg, const std::string& scene) {
  std::string s = "fn f0(x) = x\n";
  for (int k = 1; k <= levels; ++k) {
    std::string prev = "f" + std::to_string(k - 1);
    s += "fn f" + std::to_string(k) + "(x) = " + prev + "(" + arg + ") + " + prev + "(" + arg + ")\n";
  }
  return s + "scene = " + scene + "\n";
}

TEST(BoundedWork, UsedFunctionChainIsMemoised) {
  for (std::string arg : {"x", "x * 2", "{ let y = x; y }"}) {
    double t0 = cpu_now();
    Compilation c = compile_ok(doubling_chain(40, arg, "sphere(1) + 0 * f40(p.x)"));
    EXPECT_TRUE(c.scene) << arg;
    EXPECT_LT(cpu_since(t0), 1.0 * kSlowdown) << arg;
  }
}

TEST(BoundedWork, FunctionChainThroughLetsAndDomainOperations) {
  // the same thunk under another name, and the same call at a moved point
  std::string s = "fn g0(s) = s\n";
  for (int k = 1; k <= 40; ++k) {
    std::string prev = "g" + std::to_string(k - 1);
    s += "fn g" + std::to_string(k) + "(s) = { let a = s; union(" + prev + "(a), translate(" + prev +
         "(s), vec3(0.001, 0, 0))) }\n";
  }
  double t0 = cpu_now();
  // level k is used at 41 - k points (moved 0..40-k times), each once
  Compilation c = compile_ok(s + "scene = g40(sphere(1))\n");
  EXPECT_TRUE(c.scene);
  EXPECT_LT(cpu_since(t0), 1.0 * kSlowdown);
}

TEST(BoundedWork, UnusedFunctionChainIsCheap) {
  double t0 = cpu_now();
  Compilation c = compile("unused.sdf", doubling_chain(40, "x", "sphere(1)"));
  EXPECT_LT(cpu_since(t0), 1.0 * kSlowdown);
  EXPECT_TRUE(c.scene);
  std::vector<std::string> codes = diag_codes(c);
  EXPECT_EQ(codes, std::vector<std::string>(41, "W0002"));
  // errors that do not depend on the arguments are still found in unused fns
  Compilation bad = compile("unused.sdf", "fn f(x) = x + nope\nfn g(x) = sphere(1, 2)\nscene = sphere(1)\n");
  EXPECT_EQ(diag_codes(bad), (std::vector<std::string>{"E0301", "E0401"}));
}

TEST(BoundedWork, NestedLoopsFailFastWithALocatedError) {
  std::string text = "scene = union(for i in 0..1024 { union(for j in 0..1024 { union(for k in 0..1024 { sphere(1) }) }) })\n";
  ASSERT_LE(text.size(), 110u);
  double t0 = cpu_now();
  Compilation c = compile("loops.sdf", text);
  EXPECT_LT(cpu_since(t0), 1.0 * kSlowdown);
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0507"});
  const Diagnostic& d = c.diags.all()[0];
  EXPECT_EQ(c.source->text().substr(d.span.begin, d.span.end - d.span.begin), "0..1024");
  EXPECT_NE(d.message.find("limit on all loop trips together is 65536"), std::string::npos) << d.message;
}

// A loop in a function counts once per call (here each call has its own
// argument, so no memo can share them).
TEST(BoundedWork, LoopsInFunctionsCountPerCall) {
  std::string s = "fn row(y) = union(for i in 0..512 { sphere(0.4) + 0 * y })\n"
                  "scene = union(for j in 0..1024 { row(j) })\n";
  double t0 = cpu_now();
  Compilation c = compile("rows.sdf", s);
  EXPECT_LT(cpu_since(t0), 1.0 * kSlowdown);
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0507"});
}

std::string sdfc_under_memory_cap(const std::string& args) {
  // 1 GiB of address space: an unbounded reader dies (bad_alloc, exit 70).
  // Not under ASan (see kSanitized): there the test checks the rest.
  std::string cap = kSanitized ? "" : "ulimit -v 1048576; ";
  return "(" + cap + std::string(SDFC_BINARY) + " " + args + ")";
}

int shell(const std::string& cmd, std::string& err) {
  std::string file = std::filesystem::temp_directory_path() / ("sdfc_bw_" + std::to_string(::getpid()) + ".err");
  int rc = std::system(("(" + cmd + ") 2>" + file).c_str());
  err = read_file(file);
  std::filesystem::remove(file);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
}

TEST(BoundedWork, EndlessInputsStopAtTheSizeLimit) {
  for (std::string cmd : {sdfc_under_memory_cap("check /dev/zero"), "yes | " + sdfc_under_memory_cap("check -"),
                          "yes 'let a = 1' | " + sdfc_under_memory_cap("eval - --at 0,0,0")}) {
    double cpu0 = children_cpu_seconds();
    std::string err;
    EXPECT_EQ(shell(cmd, err), 1) << cmd << "\n" << err;
    EXPECT_NE(err.find("error[E0002]"), std::string::npos) << cmd << "\n" << err;
    EXPECT_NE(err.find("source size limit is 4194304 bytes"), std::string::npos) << err;
    EXPECT_EQ(err.find("internal error"), std::string::npos) << err;
    EXPECT_LT(children_cpu_seconds() - cpu0, 2.0 * kSlowdown) << cmd;  // sdfc and the writer together
  }
}

// eval streams its points: an endless stream is evaluated as it comes in
// bounded memory (12 million lines, past the 64 MiB a points file once had
// to fit in, under the 1 GiB cap), and ends when its reader goes.
TEST(BoundedWork, EndlessPointsStreamInBoundedMemory) {
  std::string scene = source_dir() + "/examples/arms.sdf", err, one;
  ASSERT_EQ(run_sdfc("eval " + scene + " --at 1,2,3", &one), 0);
  std::string out = std::filesystem::temp_directory_path() / ("sdfc_bw_" + std::to_string(::getpid()) + ".out");
  std::string cmd = "yes '1 2 3' | " + sdfc_under_memory_cap("eval " + scene + " --points -") +
                    " | head -n 12000000 | tail -n 1 >" + out;
  double cpu0 = children_cpu_seconds();
  EXPECT_EQ(shell(cmd, err), 0) << err;
  EXPECT_EQ(read_file(out), one);
  EXPECT_EQ(err.find("memory"), std::string::npos) << err;
  EXPECT_LT(children_cpu_seconds() - cpu0, 8.0 * kSlowdown);  // sdfc, yes, head and tail together
  std::filesystem::remove(out);
}

// A block of many lets: each name is one look-up, not a walk of the lets
// before it, and duplicates are found in a set (58 s for 150,000 before).
TEST(BoundedWork, ABlockOfManyLetsChecksInLinearTime) {
  std::string text = "scene = {\nlet a0 = p.x\n";
  for (int i = 1; i < 60000; ++i) text += "let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + "\n";
  text += "let a7 = 1\nsphere(1) + 0 * a59999 }\n";
  double t0 = cpu_now();
  Compilation c = compile("block.sdf", text);
  EXPECT_LT(cpu_since(t0), 2.0 * kSlowdown);
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0303"});  // the second a7, on its line
  ASSERT_FALSE(c.diags.all().empty());
  EXPECT_EQ(c.source->line_col(c.diags.all()[0].span.begin).line, 60002u);
}

}  // namespace
}  // namespace sdf::test
