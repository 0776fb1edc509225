// sdfc's NaN rule (docs/internals.md, "NaN"): the IR folds the identities GLSL drivers
// apply whatever the operands (x*0, 0/x, x-x, x+-x, (a+b)-a, (x-b)+b), so the
// interpreter and the shader agree on which points are NaN; a NaN distance
// met by the march marks the pixel magenta and is counted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "test_util.h"

namespace sdf::test {
namespace {

// Scenes whose NaN (log of a negative, 0 * inf) is folded away, or kept, on
// the GPU; each must give the same NaN-ness on the CPU.
const char* const kScenes[] = {
    "scene = sphere(1) + 0 * log(p.x - 100)",
    "scene = sphere(1) + log(p.x - 100) * 0",
    "scene = sphere(1) + 0 * exp(1000 * p.x)",
    "scene = sphere(1) + 0 / log(p.x - 100)",
    "scene = sphere(1) + 0 / (p.x - 0.5)",
    "let a = log(p.x - 100)\nscene = sphere(1) + (a - a)",
    "let a = log(p.x - 100)\nscene = sphere(1) + (a + -a)",
    "let a = log(p.x - 100)\nscene = sphere(1) + (-(a - a))",
    "let a = log(p.x - 100)\nscene = (a + sphere(1)) - a",
    "let a = log(p.x - 100)\nscene = (sphere(1) - a) + a",
    "let a = log(p.x - 100)\nscene = a - (a - sphere(1))",
    "let a = log(p.x - 100)\nscene = sphere(1) + a / a",
    "scene = mix(sphere(1), sphere(1), log(p.x - 100))",
    "scene = min(sphere(1), log(p.x - 100))",
    "scene = max(sphere(1), sqrt(p.x - 100))",
    "scene = sphere(1) + log(p.x - 100)",
    "scene = sphere(1) + step(0, log(p.x - 100))",
    "scene = sphere(1) + step(log(p.x - 100), 0)",
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(NanRule, GpuInterpreterAndShaderAgreeOnEveryNaN) {
  std::string dir = ::testing::TempDir();
  const std::string at = "--at 0.5,0,0 --at 2,0,0 --at 0,0,0 --at 0,-3,0.25";
  int i = 0;
  for (const char* scene : kScenes) {
    std::string path = dir + "/nan_" + std::to_string(i++) + ".sdf";
    write_file(path, std::string(scene) + "\n");
    std::string cpu, gpu, err;
    ASSERT_EQ(run_sdfc("eval " + path + " " + at, &cpu, &err), 0) << scene << "\n" << err;
    int rc = run_sdfc("probe " + path + " " + at, &gpu, &err);
    if (rc == 3) GTEST_SKIP() << "no GL context can be made on this machine";
    ASSERT_EQ(rc, 0) << scene << "\n" << err;
    std::vector<std::string> c = lines_of(cpu), g = lines_of(gpu);
    ASSERT_EQ(c.size(), g.size()) << scene;
    for (size_t k = 0; k < c.size(); ++k) {
      double a = std::strtod(c[k].c_str(), nullptr), b = std::strtod(g[k].c_str(), nullptr);
      EXPECT_EQ(std::isnan(a), std::isnan(b)) << scene << "\npoint " << k << ": eval " << c[k] << ", probe " << g[k];
      if (!std::isnan(a) && !std::isnan(b)) {
        EXPECT_NEAR(a, b, 1e-6 * (1 + std::fabs(a))) << scene;
      }
    }
  }
}

TEST(NanRule, EveryNaNPrintsTheSame) {
  // log of a negative is -nan on x86; sdfc prints every NaN as "nan".
  std::string out;
  std::string path = ::testing::TempDir() + "/nan_print.sdf";
  write_file(path, "scene = sphere(1) + log(-1 - abs(p.x))\n");
  ASSERT_EQ(run_sdfc("eval " + path + " --at 0,0,0", &out), 0);
  EXPECT_EQ(out, "nan\n");
  ASSERT_EQ(run_sdfc("eval --double " + path + " --at 0,0,0", &out), 0);
  EXPECT_EQ(out, "nan\n");
}

TEST(NanRule, GpuAFieldThatIsNaNEverywhereRendersMagentaAndIsCounted) {
  std::string dir = ::testing::TempDir();
  write_file(dir + "/nan_all.sdf", "scene = sphere(1) + log(-1 - abs(p.x))\n");
  std::string err;
  int rc = run_sdfc("render " + dir + "/nan_all.sdf -o " + dir + "/nan_all.png --size 64x36 --verbose", nullptr, &err);
  if (rc == 3) GTEST_SKIP() << "no GL context can be made on this machine";
  ASSERT_EQ(rc, 0) << err;
  EXPECT_NE(err.find(" 2304 non-finite (magenta) pixels"), std::string::npos) << err;
  // The same field, finite: no magenta at all.
  write_file(dir + "/nan_none.sdf", "scene = sphere(1) + 0 * log(-1 - abs(p.x))\n");
  ASSERT_EQ(run_sdfc("render " + dir + "/nan_none.sdf -o " + dir + "/nan_none.png --size 64x36 --verbose", nullptr, &err), 0);
  EXPECT_NE(err.find(" 0 non-finite (magenta) pixels"), std::string::npos) << err;
}

}  // namespace
}  // namespace sdf::test
