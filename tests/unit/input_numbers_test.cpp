// Every number sdfc reads from the user goes through read_number
// (compiler/source.h): an underflow reads as the nearest value of the type the
// number is used as (a denormal or a zero of its sign), an overflow is an
// error naming that type's range. First the function itself, then each site
// through the real sdfc binary: scene literals, --set, --time, --fps, --at and
// points files in float and double, --eye, --pixel and --shard.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "source.h"
#include "test_util.h"

namespace sdf {
namespace {

using test::run_sdfc;
using test::write_file;

// ---- read_number itself ----

template <class T>
void expect_value(const char* text, T want, bool underflowed) {
  NumberRead<T> r = read_number<T>(text);
  EXPECT_EQ(r.fault, NumberFault::None) << text;
  EXPECT_EQ(r.value, want) << text;
  EXPECT_EQ(std::signbit(r.value), std::signbit(want)) << text;
  EXPECT_EQ(r.underflowed, underflowed) << text;
}

template <class T>
void expect_fault(const char* text, NumberFault fault) {
  NumberRead<T> r = read_number<T>(text);
  EXPECT_EQ(r.fault, fault) << text;
  EXPECT_FALSE(r.underflowed) << text;
}

TEST(ReadNumber, FloatUnderflowReadsAsTheNearestFloatAndOverflowIsAFault) {
  expect_value<float>("1e-50", 0.0f, true);
  expect_value<float>("1e-400", 0.0f, true);
  expect_value<float>("-1e-400", -0.0f, true);
  expect_value<float>("1e-45", std::numeric_limits<float>::denorm_min(), false);
  // Half the smallest denormal (about 7.006e-46) is the edge: below it, 0.
  expect_value<float>("7e-46", 0.0f, true);
  expect_value<float>("8e-46", std::numeric_limits<float>::denorm_min(), false);
  expect_value<float>("0e-999", 0.0f, false);
  expect_value<float>("-0", -0.0f, false);
  // The largest float, and just past it where float rounds to infinity.
  expect_value<float>("3.4028235e38", FLT_MAX, false);
  expect_fault<float>("3.4028236e38", NumberFault::BeyondRange);
  expect_fault<float>("1e39", NumberFault::BeyondRange);
  expect_fault<float>("-1e39", NumberFault::BeyondRange);
  expect_fault<float>("1e400", NumberFault::BeyondRange);
}

TEST(ReadNumber, DoubleUnderflowReadsAsTheNearestDoubleAndOverflowIsAFault) {
  expect_value<double>("1e-50", 1e-50, false);
  expect_value<double>("1e-400", 0.0, true);
  expect_value<double>("-1e-400", -0.0, true);
  expect_value<double>("1e-45", 1e-45, false);
  expect_value<double>("4e-324", std::numeric_limits<double>::denorm_min(), false);
  expect_value<double>("2e-324", 0.0, true);
  expect_value<double>("1e39", 1e39, false);
  expect_value<double>("1.7976931348623157e308", DBL_MAX, false);
  expect_fault<double>("1.7976931348623159e308", NumberFault::BeyondRange);
  expect_fault<double>("1e400", NumberFault::BeyondRange);
  expect_fault<double>("-1e400", NumberFault::BeyondRange);
}

TEST(ReadNumber, OnlyWholeDecimalNumbersAreNumbers) {
  for (const char* bad : {"0x10", "", " 1", "1 ", "1e", "1e+", "++1", "+-1", "1,5", "abc", "1.5.2", "-"}) {
    expect_fault<double>(bad, NumberFault::NotANumber);
    expect_fault<float>(bad, NumberFault::NotANumber);
  }
  expect_value<double>("+.5", 0.5, false);
  expect_value<double>("5.", 5.0, false);
  expect_value<double>("-2E3", -2000.0, false);
  for (const char* t : {"nan", "inf", "-inf", "infinity", "NaN"}) {
    expect_fault<double>(t, NumberFault::NotFinite);
    expect_fault<float>(t, NumberFault::NotFinite);
  }
  EXPECT_TRUE(std::isnan(read_number<float>("nan").value));
  EXPECT_EQ(read_number<double>("-inf").value, -std::numeric_limits<double>::infinity());
}

TEST(ReadNumber, IntegersAreWholeAndInRange) {
  expect_value<int>("2147483647", 2147483647, false);
  expect_value<int>("+7", 7, false);
  expect_fault<int>("2147483648", NumberFault::BeyondRange);
  expect_value<long>("2147483648", 2147483648L, false);
  expect_fault<long>("99999999999999999999", NumberFault::BeyondRange);
  for (const char* bad : {"1.5", "1e3", "0x10", "nan", ""}) expect_fault<int>(bad, NumberFault::NotANumber);
}

TEST(ReadNumber, MessagesSayWhatIsWrong) {
  EXPECT_EQ(number_fault_text<double>("1e400", NumberFault::BeyondRange),
            "'1e400' is beyond the range of a double (about 1.8e308)");
  EXPECT_EQ(number_fault_text<float>("1e39", NumberFault::BeyondRange), "'1e39' is beyond the range of a float (about 3.4e38)");
  EXPECT_EQ(number_fault_text<double>("0x10", NumberFault::NotANumber), "'0x10' is not a number");
  EXPECT_EQ(number_fault_text<int>("1.5", NumberFault::NotANumber), "'1.5' is not a whole number");
  EXPECT_EQ(number_fault_text<double>("nan", NumberFault::NotFinite), "'nan' is not a finite number");
  EXPECT_EQ(number_fault_text<double>("1", NumberFault::None), "");
  EXPECT_EQ(underflow_text<float>("1e-50"), "'1e-50' underflows a float (the smallest is about 1.4e-45): it reads as 0");
}

// ---- each site, through sdfc ----

struct Result {
  int rc;
  std::string out, err;
};

Result sdfc(const std::string& args) {
  Result r;
  r.rc = run_sdfc(args, &r.out, &r.err);
  return r;
}

// A scene file in the test's temporary folder.
std::string scene_file(const std::string& name, const std::string& text) {
  std::string path = ::testing::TempDir() + "/input_numbers_" + name;
  write_file(path, text);
  return path;
}

std::string sphere() { return scene_file("sphere.sdf", "scene = sphere(1)\n"); }

// The headline defect: 1e-50 read as infinity, so the sphere printed inf.
TEST(InputNumbers, EvalAtATinyCoordinateOnAUnitSpherePrintsMinusOne) {
  for (const char* prec : {"", " --double"}) {
    Result r = sdfc("eval " + sphere() + prec + " --at 1e-50,0,0");
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.out, "-1\n") << prec;
  }
}

// --at and a points file read one way: as the evaluation's type. nan and inf
// are taken as written (a point there); an overflow of that type is an error.
TEST(InputNumbers, AtAndPointsReadAsTheEvaluationsType) {
  struct Case {
    const char* v;
    const char* in_float;   // the output, or what the error says
    const char* in_double;
  };
  for (const Case& k : {Case{"1e-50", "-1\n", "-1\n"}, Case{"1e-400", "-1\n", "-1\n"}, Case{"-1e-400", "-1\n", "-1\n"},
                        Case{"1e-45", "-1\n", "-1\n"},
                        Case{"1e39", "'1e39' is beyond the range of a float (about 3.4e38)", "9.9999999999999994e+38\n"},
                        Case{"1e400", "'1e400' is beyond the range of a float", "'1e400' is beyond the range of a double"},
                        Case{"nan", "nan\n", "nan\n"}, Case{"inf", "inf\n", "inf\n"},
                        Case{"0x10", "'0x10' is not a number", "'0x10' is not a number"}}) {
    std::string points = scene_file("points.txt", std::string("0 0 ") + k.v + "\n");
    for (bool dbl : {false, true}) {
      std::string want = dbl ? k.in_double : k.in_float, prec = dbl ? " --double" : "";
      bool ok = want.back() == '\n';
      Result at = sdfc("eval " + sphere() + prec + " --at 0,0," + k.v);
      Result file = sdfc("eval " + sphere() + prec + " --points " + points);
      if (ok) {
        EXPECT_EQ(at.rc, 0) << k.v << prec << at.err;
        EXPECT_EQ(at.out, want) << k.v << prec;
        EXPECT_EQ(file.rc, 0) << k.v << prec << file.err;
        EXPECT_EQ(file.out, want) << k.v << prec;
        continue;
      }
      EXPECT_EQ(at.rc, 2) << k.v << prec;
      EXPECT_NE(at.err.find("--at expects X,Y,Z, got '0,0," + std::string(k.v) + "': " + want), std::string::npos) << at.err;
      EXPECT_EQ(file.rc, 1) << k.v << prec;
      EXPECT_NE(file.err.find(points + ":1:5: error: " + want), std::string::npos) << file.err;
    }
  }
}

// probe reads its points the same way, in float (the shader's type); it
// fails before it needs a GL context.
TEST(InputNumbers, ProbeReadsPointsAsFloats) {
  Result r = sdfc("probe " + sphere() + " --at 1e39,0,0");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("'1e39' is beyond the range of a float (about 3.4e38)"), std::string::npos) << r.err;
}

// Scene literals: the value is kept in double but must fit a float.
TEST(InputNumbers, SceneLiteralsReadAsFloatsRange) {
  struct Case {
    const char* v;
    const char* says;  // a diagnostic's text, or "" for none
    int rc;
  };
  for (const Case& k : {Case{"1e-50", "warning[W0003]: number '1e-50' underflows a float", 0},
                        Case{"1e-400", "warning[W0003]: number '1e-400' underflows a float", 0},
                        Case{"-1e-400", "warning[W0003]: number '1e-400' underflows a float", 0}, Case{"1e-45", "", 0},
                        Case{"1e39", "error[E0104]: number '1e39' is beyond the range of a float (about 3.4e38)", 1},
                        Case{"1e400", "error[E0104]: number '1e400' is beyond the range of a float (about 3.4e38)", 1},
                        Case{"nan", "error[E0301]: unknown name 'nan'", 1}, Case{"inf", "error[E0301]: unknown name 'inf'", 1},
                        Case{"0x10", "error[E0103]: malformed number '0x10'", 1}}) {
    std::string path = scene_file("literal.sdf", std::string("scene = sphere(1) + ") + k.v + "\n");
    for (const char* prec : {"", " --double"}) {
      Result r = sdfc("eval " + path + prec + " --at 0,0,0");
      EXPECT_EQ(r.rc, k.rc) << k.v << r.err;
      if (*k.says == 0) {
        EXPECT_EQ(r.err, "") << k.v;
      } else {
        EXPECT_NE(r.err.find(path + ":1:"), std::string::npos) << r.err;
      }
      EXPECT_NE(r.err.find(k.says), std::string::npos) << r.err;
      if (k.rc == 0) {
        EXPECT_EQ(r.out, "-1\n") << k.v << prec;
      }
    }
  }
}

// --set and --time are doubles on the host; nan and inf are refused.
TEST(InputNumbers, SetAndTimeReadAsDoubles) {
  std::string scene = scene_file("param.sdf", "param r = 0 in [-1, 2]\nscene = sphere(1) + r + 0 * t\n");
  struct Case {
    const char* v;
    const char* set_says;   // "" when it reads fine
    const char* time_says;
  };
  for (const Case& k : {Case{"1e-50", "", ""}, Case{"1e-400", "", ""}, Case{"-1e-400", "", ""}, Case{"1e-45", "", ""},
                        Case{"1e39", "--set r=1e39: out of the param's range [-1, 2]",
                             "--time 1e+39 is beyond the range of a float (about 3.4e38), the shader's time"},
                        Case{"1e400", "--set r: '1e400' is beyond the range of a double (about 1.8e308)",
                             "--time: '1e400' is beyond the range of a double (about 1.8e308)"},
                        Case{"nan", "--set r: 'nan' is not a finite number", "--time: 'nan' is not a finite number"},
                        Case{"inf", "--set r: 'inf' is not a finite number", "--time: 'inf' is not a finite number"},
                        Case{"0x10", "--set r: '0x10' is not a number", "--time: '0x10' is not a number"}}) {
    Result set = sdfc("eval " + scene + " --at 0,0,0 --set r=" + k.v);
    Result time = sdfc("eval " + scene + " --at 0,0,0 --time " + k.v);
    EXPECT_EQ(set.rc, *k.set_says ? 2 : 0) << k.v << set.err;
    EXPECT_EQ(time.rc, *k.time_says ? 2 : 0) << k.v << time.err;
    EXPECT_NE(set.err.find(k.set_says), std::string::npos) << set.err;
    EXPECT_NE(time.err.find(k.time_says), std::string::npos) << time.err;
    if (*k.set_says == 0) {
      EXPECT_EQ(set.out, "-1\n") << k.v;
    }
    if (*k.time_says == 0) {
      EXPECT_EQ(time.out, "-1\n") << k.v;
    }
  }
  // A value that reads as 0 is then checked like 0: an fps of 1e-400 is 0.
  Result fps = sdfc("render " + sphere() + " -o " + ::testing::TempDir() + "/never_%04d.png --frames 2 --fps 1e-400");
  EXPECT_EQ(fps.rc, 2);
  EXPECT_NE(fps.err.find("--fps must be a positive number"), std::string::npos) << fps.err;
}

// The camera's vectors are doubles on the host.
TEST(InputNumbers, CameraVectorsReadAsDoubles) {
  std::string trace = "trace " + sphere() + " --size 8x8 --pixel 4,4 --target 0,0,0 --eye ";
  for (const char* v : {"1e-50", "1e-400", "-1e-400", "1e-45"}) {
    Result r = sdfc(trace + v + ",0,5");
    EXPECT_EQ(r.rc, 0) << v << r.err;
  }
  struct Case {
    const char* v;
    const char* says;
  };
  for (const Case& k : {Case{"1e400", "'1e400' is beyond the range of a double (about 1.8e308)"},
                        Case{"nan", "'nan' is not a finite number"}, Case{"inf", "'inf' is not a finite number"},
                        Case{"0x10", "'0x10' is not a number"}}) {
    Result r = sdfc(trace + k.v + ",0,5");
    EXPECT_EQ(r.rc, 2) << k.v;
    EXPECT_NE(r.err.find("--eye expects X,Y,Z"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(k.says), std::string::npos) << r.err;
  }
}

// --pixel and --shard are whole numbers; one past the type is said to be.
TEST(InputNumbers, PixelAndShardAreWholeNumbers) {
  std::string trace = "trace " + sphere() + " --size 8x8 --pixel ";
  Result big = sdfc(trace + "99999999999999999999,0");
  EXPECT_EQ(big.rc, 2);
  EXPECT_NE(big.err.find("'99999999999999999999' is beyond the range of a long"), std::string::npos) << big.err;
  for (const char* v : {"1e-50", "0x10", "nan", "1.5"}) {
    Result r = sdfc(trace + v + ",0");
    EXPECT_EQ(r.rc, 2) << v;
    EXPECT_NE(r.err.find("'" + std::string(v) + "' is not a whole number"), std::string::npos) << r.err;
  }
  std::string render = "render " + sphere() + " -o " + ::testing::TempDir() + "/never.png --size 8x8 --shard ";
  Result shard = sdfc(render + "0/99999999999");
  EXPECT_EQ(shard.rc, 2);
  EXPECT_NE(shard.err.find("'99999999999' is beyond the range of an int"), std::string::npos) << shard.err;
  Result hex = sdfc(render + "0x1/2");
  EXPECT_EQ(hex.rc, 2);
  EXPECT_NE(hex.err.find("'0x1' is not a whole number"), std::string::npos) << hex.err;
  EXPECT_FALSE(std::filesystem::exists(::testing::TempDir() + "/never.png"));
}

}  // namespace
}  // namespace sdf
