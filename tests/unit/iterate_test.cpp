// iterate: the fractal examples against hand-written C++ distance estimators
// at random points (float and double), the loop marks against the state at
// each trip, the trip and node limits just under and just over, the errors,
// and acos/asin against the C library.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

template <class T> T fmod_glsl(T a, T b) { return a - b * std::floor(a / b); }

// iq's Menger sponge, four trips, as examples/menger.sdf writes it.
template <class T> T menger(T x, T y, T z) {
  T qx = std::fabs(x) - 1, qy = std::fabs(y) - 1, qz = std::fabs(z) - 1;
  T ox = std::max(qx, T(0)), oy = std::max(qy, T(0)), oz = std::max(qz, T(0));
  T d = std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max(qx, std::max(qy, qz)), T(0));
  T s = 1;
  for (int m = 0; m < 4; ++m) {
    T ax = fmod_glsl(x * s, T(2)) - 1, ay = fmod_glsl(y * s, T(2)) - 1, az = fmod_glsl(z * s, T(2)) - 1;
    s *= 3;
    T rx = std::fabs(1 - 3 * std::fabs(ax)), ry = std::fabs(1 - 3 * std::fabs(ay)), rz = std::fabs(1 - 3 * std::fabs(az));
    T c = (std::min(std::max(rx, ry), std::min(std::max(ry, rz), std::max(rz, rx))) - 1) / s;
    d = std::max(d, c);
  }
  return std::min(d, y + 1);  // the example's floor, plane(h: 1)
}

// The power-8 Mandelbulb's estimator, 8 trips, bailout 2 tested before each
// trip, as examples/mandelbulb.sdf writes it (iq's polynomial z^8).
template <class T> T mandelbulb(T px, T py, T pz) {
  T x = px, y = py, z = pz, dz = 1;
  for (int i = 0; i < 8; ++i) {
    T m = x * x + y * y + z * z;
    if (m > 256) break;
    dz = 8 * m * m * m * std::sqrt(m) * dz + 1;
    T x2 = x * x, y2 = y * y, z2 = z * z, x4 = x2 * x2, y4 = y2 * y2, z4 = z2 * z2;
    T k3 = x2 + z2;
    T k2 = 1 / std::sqrt(std::max(k3 * k3 * k3 * k3 * k3 * k3 * k3, T(1e-37)));
    T k1 = x4 + y4 + z4 - 6 * y2 * z2 - 6 * x2 * y2 + 2 * z2 * x2;
    T k4 = x2 - y2 + z2;
    T nx = px + 64 * x * y * z * (x2 - z2) * k4 * (x4 - 6 * x2 * z2 + z4) * k1 * k2;
    T ny = py + (-16 * y2 * k3 * k4 * k4 + k1 * k1);
    T nz = pz + -8 * y * k4 * (x4 * x4 - 28 * x4 * x2 * z2 + 70 * x4 * z4 - 28 * x2 * z2 * z4 + z4 * z4) * k1 * k2;
    x = nx, y = ny, z = nz;
  }
  T len = std::sqrt(x * x + y * y + z * z);
  return T(0.5) * std::log(std::max(len, T(1e-6))) * len / dz;
}

Compilation example(const char* name, const char* folder = "examples") {
  return compile_ok(read_file(std::filesystem::path(source_dir()) / folder / name), name);
}

// The largest |sdfc - reference| over random points in [-lo, lo]^3, float
// and double, each against the reference in its own precision.
template <class F> std::array<double, 2> worst_difference(const Scene& s, F reference, double reach, int n) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-reach, reach);
  std::array<double, 2> worst{0, 0};
  for (int k = 0; k < n; ++k) {
    double x = u(rng), y = u(rng), z = u(rng);
    float fx = static_cast<float>(x), fy = static_cast<float>(y), fz = static_cast<float>(z);
    worst[0] = std::max(worst[0], std::fabs(double(ef.eval_one(fx, fy, fz)) - double(reference(fx, fy, fz))));
    worst[1] = std::max(worst[1], std::fabs(ed.eval_one(x, y, z) - reference(x, y, z)));
  }
  return worst;
}

TEST(Iterate, MengerMatchesHandWritten) {
  Compilation c = example("menger.sdf");
  ASSERT_TRUE(c.scene);
  auto worst = worst_difference(*c.scene, [](auto x, auto y, auto z) { return menger(x, y, z); }, 1.5, 20000);
  std::printf("[ menger: largest difference ] float %.3g, double %.3g\n", worst[0], worst[1]);
  EXPECT_LT(worst[0], 1e-6);
  EXPECT_LT(worst[1], 1e-14);
}

TEST(Iterate, MandelbulbMatchesHandWritten) {
  Compilation c = example("mandelbulb.sdf");
  ASSERT_TRUE(c.scene);
  auto worst = worst_difference(*c.scene, [](auto x, auto y, auto z) { return mandelbulb(x, y, z); }, 1.3, 20000);
  std::printf("[ mandelbulb: largest difference ] float %.3g, double %.3g\n", worst[0], worst[1]);
  EXPECT_LT(worst[0], 1e-5);
  EXPECT_LT(worst[1], 1e-12);
}

// A compiled scene's value at one point, in double.
double value_at(const std::string& text, double x = 0, double y = 0, double z = 0) {
  Compilation c = compile_ok(text);
  return c.scene ? eval_at(*c.scene, x, y, z, true) : NAN;
}

TEST(Iterate, AssignmentsSeeTheOnesBefore) {
  // x = 2, y = 2; x = 3, y = 5 (in order); swapped lines: y = 1, x = 2; y = 3, x = 3
  EXPECT_EQ(value_at("scene = iterate (x = 1, y = 0) for i in 0..2 { x = x + 1; y = y + x } -> y"), 5);
  EXPECT_EQ(value_at("scene = iterate (x = 1, y = 0) for i in 0..2 { y = y + x; x = x + 1 } -> y"), 3);
  // the loop variable, from a start other than 0; no trips keep the initial state
  EXPECT_EQ(value_at("scene = iterate (s = 0) for i in 3..6 { s = s * 10 + i } -> s"), 345);
  EXPECT_EQ(value_at("scene = iterate (s = 7) for i in 2..2 { s = s + 1 } -> s"), 7);
}

TEST(Iterate, StateDependsOnThePointThroughADomainOperation) {
  // the iterate inside a translate reads the moved point: at x = 3, p - 1 = 2 folds to 1.5 then 1
  const char* text = "scene = translate(iterate (q = p) for i in 0..2 { q = abs(q) - 0.5 } -> length(q) - 0.1, vec3(1, 0, 0))";
  EXPECT_NEAR(value_at(text, 3, 0, 0), 0.9, 1e-12);
  // two copies of one iterate mirrored in y: the state's y differs where x is the same
  const char* mirrored = "fn f() = iterate (q = p) for i in 0..1 { q = q - vec3(0, 1, 0) } -> length(q)\n"
                         "scene = min(f(), mirror(f(), vec3(0, 1, 0))) - 0.5";
  EXPECT_NEAR(value_at(mirrored, 0, -1, 0), -0.5, 1e-12);
  EXPECT_NEAR(value_at(mirrored, 0, 1, 0), -0.5, 1e-12);
}

// The marks: one per iterate, trips + 1 boundaries, each the state's
// components; evaluated with the interpreter they are the state at each trip.
TEST(Iterate, MarksHoldTheStateAtEachTrip) {
  Compilation c = compile_ok("scene = iterate (q = p, d = length(p)) for i in 0..3 {\n"
                             "  q = abs(q) - 0.5\n  d = min(d, length(q) - 0.1)\n} -> d");
  ASSERT_TRUE(c.scene);
  const Ir& ir = c.scene->ir;
  ASSERT_EQ(ir.loop_marks().size(), 1u);
  const Ir::LoopMark& m = ir.loop_marks()[0];
  ASSERT_EQ(m.boundary.size(), 4u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int n = 0; n < 50; ++n) {
    std::array<double, 4> state{u(rng), u(rng), u(rng), 0};
    state[3] = std::sqrt(state[0] * state[0] + state[1] * state[1] + state[2] * state[2]);
    double px = state[0], py = state[1], pz = state[2];
    for (size_t k = 0; k < m.boundary.size(); ++k) {
      ASSERT_EQ(m.boundary[k].size(), 4u);
      Tape tape = make_tape(ir, m.boundary[k]);
      Evaluator<double> ev(tape);
      std::vector<double> out(4);
      std::vector<double*> outs{&out[0], &out[1], &out[2], &out[3]};
      ev.eval_all(&px, &py, &pz, 1, outs.data());
      for (size_t j = 0; j < 4; ++j) EXPECT_NEAR(out[j], state[j], 1e-12) << "trip " << k << " component " << j;
      for (size_t j = 0; j < 3; ++j) state[j] = std::fabs(state[j]) - 0.5;
      state[3] = std::min(state[3], std::sqrt(state[0] * state[0] + state[1] * state[1] + state[2] * state[2]) - 0.1);
    }
  }
}

// With an exit test the done flag is one more state value: false entering
// trip 0, then whether the test has held before the trip.
TEST(Iterate, MarksCarryTheDoneFlag) {
  Compilation c = compile_ok("scene = iterate (q = p.x, n = p.y) for i in 0..5 until q > 1 {\n"
                             "  q = 2 * q\n  n = n + q\n} -> q + n");
  ASSERT_TRUE(c.scene);
  const Ir& ir = c.scene->ir;
  ASSERT_EQ(ir.loop_marks().size(), 1u);
  const Ir::LoopMark& m = ir.loop_marks()[0];
  ASSERT_EQ(m.boundary.size(), 6u);
  for (double x : {0.05, 0.3, 0.7, 1.5, -2.0}) {
    double y = 0.25, q = x, n = y, done = 0;
    for (size_t k = 0; k < m.boundary.size(); ++k) {
      ASSERT_EQ(m.boundary[k].size(), 3u);
      Tape tape = make_tape(ir, m.boundary[k]);
      Evaluator<double> ev(tape);
      std::vector<double> out(3);
      std::vector<double*> outs{&out[0], &out[1], &out[2]};
      double z = 0;
      ev.eval_all(&x, &y, &z, 1, outs.data());
      EXPECT_EQ(out[0], q) << "x " << x << " trip " << k;
      EXPECT_EQ(out[1], n) << "x " << x << " trip " << k;
      EXPECT_EQ(out[2], done) << "x " << x << " trip " << k;
      if (q > 1) done = 1;
      if (!done) {
        q = 2 * q;
        n = n + q;
      }
    }
  }
}

TEST(Iterate, TripLimitsJustUnderAndOver) {
  auto text = [](int trips) {
    return "scene = iterate (s = length(p)) for i in 0.." + std::to_string(trips) + " { s = s + 1 } -> s";
  };
  CompileOptions opt;
  opt.check.max_loop_trips = 100;
  EXPECT_TRUE(compile("t.sdf", text(100), opt).scene);
  EXPECT_EQ(diag_codes(compile("t.sdf", text(101), opt)), std::vector<std::string>{"E0502"});
  // all loops together: two iterates of 60 trips pass a limit of 120, not 119
  std::string two = "let a = iterate (s = length(p)) for i in 0..60 { s = s + 1 } -> s\n"
                    "let b = iterate (s = p.x) for i in 0..60 { s = s * 2 } -> s\nscene = a + b";
  opt.check.max_total_trips = 120;
  EXPECT_TRUE(compile("t.sdf", two, opt).scene);
  opt.check.max_total_trips = 119;
  EXPECT_EQ(diag_codes(compile("t.sdf", two, opt)), std::vector<std::string>{"E0507"});
}

TEST(Iterate, NodeLimitJustUnderAndOver) {
  // each trip makes a handful of nodes: find the size of 40 trips, then set
  // the limit at it and one below
  std::string text = "scene = iterate (q = p) for i in 0..40 { q = abs(q) - 0.01 * i } -> length(q) - 1";
  Compilation free = compile_ok(text);
  ASSERT_TRUE(free.scene);
  CompileOptions opt;
  size_t lo = 16, hi = 100000;  // the smallest limit that passes, by bisection
  while (lo < hi) {
    size_t mid = (lo + hi) / 2;
    opt.ir.max_nodes = mid;
    if (compile("t.sdf", text, opt).scene) hi = mid;
    else lo = mid + 1;
  }
  opt.ir.max_nodes = lo;
  EXPECT_TRUE(compile("t.sdf", text, opt).scene);
  opt.ir.max_nodes = lo - 1;
  EXPECT_EQ(diag_codes(compile("t.sdf", text, opt)), std::vector<std::string>{"E0503"});
  EXPECT_GT(lo, 40u * 6);  // the trips are unrolled: six nodes a trip at least
}

TEST(Iterate, ErrorsAreLocated) {
  Compilation c = compile("t.sdf", "let v = iterate (z = 1) for i in 0..2 {\n  z = vec2(z)\n} -> z\nscene = length(p) - v");
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0531"});
  const Diagnostic& d = c.diags.all()[0];
  EXPECT_EQ(c.source->line_col(d.span.begin).line, 2u);
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(c.source->line_col(d.notes[0].span.begin).line, 1u);  // the initial value
  Compilation w = compile("t.sdf", "scene = iterate (z = p) for i in 0..2 { r = 1 } -> length(z)");
  EXPECT_EQ(diag_codes(w), std::vector<std::string>{"E0530"});
}

// acos and asin: within 1e-6 of the C library over [-1, 1] in float, and
// clamped outside.
TEST(Iterate, AcosAsinAccuracy) {
  for (const char* fn : {"acos", "asin"}) {
    Compilation c = compile_ok(std::string("scene = ") + fn + "(p.x)");
    ASSERT_TRUE(c.scene);
    Tape tape = make_tape(c.scene->ir, c.scene->distance());
    Evaluator<float> ef(tape);
    Evaluator<double> ed(tape);
    double worst_f = 0, worst_d = 0;
    for (int k = -20000; k <= 20000; ++k) {
      double x = k / 20000.0;
      double want = fn[1] == 'c' ? std::acos(x) : std::asin(x);
      double xf = static_cast<float>(x);  // the float interpreter's input, exactly
      double want_f = fn[1] == 'c' ? std::acos(xf) : std::asin(xf);
      worst_f = std::max(worst_f, std::fabs(ef.eval_one(static_cast<float>(x), 0, 0) - want_f));
      worst_d = std::max(worst_d, std::fabs(ed.eval_one(x, 0, 0) - want));
    }
    std::printf("[ %s: largest error ] float %.3g, double %.3g\n", fn, worst_f, worst_d);
    EXPECT_LT(worst_f, 1e-6) << fn;
    EXPECT_LT(worst_d, 1e-15) << fn;
    double outside = fn[1] == 'c' ? 0 : M_PI / 2;
    EXPECT_EQ(ed.eval_one(1.5, 0, 0), outside) << fn;
  }
}

// The issue asks the fractal examples to stay under 200 lines of GLSL: the
// map() that `sdfc glsl` writes for the Menger sponge (four trips, unrolled).
TEST(Iterate, TheMengerSpongesMapIsUnder200Lines) {
  std::string out;
  ASSERT_EQ(run_sdfc("glsl " + source_dir() + "/examples/menger.sdf", &out), 0);
  size_t begin = out.find("float map(vec3 p) {");
  ASSERT_NE(begin, std::string::npos);
  size_t end = out.find("\n}\n", begin);
  ASSERT_NE(end, std::string::npos);
  long lines = std::count(out.begin() + static_cast<long>(begin), out.begin() + static_cast<long>(end), '\n') + 2;
  std::printf("[ menger map() ] %ld lines\n", lines);
  EXPECT_LT(lines, 200);
  EXPECT_GT(lines, 20);  // the map really is there, not an empty function
}

}  // namespace
}  // namespace sdf::test
