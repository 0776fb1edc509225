// Well-formed scenes from a grammar, for the generated-scene differential
// (scene_differential_test.cpp with a fixed seed, and the fuzz
// target tests/fuzz/fuzz_scene_differential.cpp, whose input bytes make the
// choices).
//
// A scene is `scene = SHAPE` where a shape is a built-in primitive, a
// combination or a move of shapes, or a scalar field over p; scalar fields
// are built from the core ops and the built-in math functions (pow, atan,
// sqrt, log, mod, clamp, smoothstep, mix, step...) over p.x, p.y, p.z and
// awkward constants: zeros of both signs, 1e-30, 1e30, negative exponents,
// the operands where GLSL leaves a built-in undefined (pow(0, y <= 0),
// log(0), sqrt(-1), mod(x, 0), atan(0, 0), a NaN from 0 * inf). The checker
// may still refuse some (a size it can prove negative, a value certainly
// beyond float): the callers count and skip those. Header only: the fuzz
// targets link only the compiler library.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

namespace sdf::test {

class SceneGen {
 public:
  // next() gives the choices: any sequence of numbers makes a scene.
  explicit SceneGen(std::function<uint32_t()> next) : next_(std::move(next)) {}

  // One scene's text, a shape of at most `depth` levels.
  std::string scene(int depth = 4) { return "scene = " + shape(depth) + "\n"; }

 private:
  std::function<uint32_t()> next_;
  int pick(int n) { return static_cast<int>(next_() % static_cast<uint32_t>(n)); }

  std::string constant() {
    static const char* const kConstants[] = {"0",    "-0",    "1",    "-1",    "0.5",  "-2.5",  "2",
                                             "3",    "1e-30", "1e30", "-1e30", "-0.5", "1e-20", "100"};
    return kConstants[pick(sizeof kConstants / sizeof kConstants[0])];
  }
  // A size for a primitive: positive, from tiny to large.
  std::string size() {
    static const char* const kSizes[] = {"0.5", "1", "0.25", "1e-30", "2", "1e20"};
    return kSizes[pick(sizeof kSizes / sizeof kSizes[0])];
  }
  std::string leaf() {
    switch (pick(5)) {
      case 0: return "p.x";
      case 1: return "p.y";
      case 2: return "p.z";
      case 3: return "length(p)";
      default: return constant();
    }
  }
  std::string call(const char* name, const std::string& a) { return std::string(name) + "(" + a + ")"; }
  std::string call(const char* name, const std::string& a, const std::string& b) {
    return std::string(name) + "(" + a + ", " + b + ")";
  }

  std::string scalar(int depth) {
    if (depth <= 0 || pick(5) == 0) return leaf();
    std::string a = scalar(depth - 1);
    static const char* const kUnary[] = {"abs", "sign", "floor", "fract", "sqrt", "sin",
                                         "cos", "exp",  "exp2",  "log",   "log2"};
    static const char* const kBinary[] = {"min", "max", "mod", "pow", "atan", "step"};
    static const char* const kInfix[] = {" + ", " - ", " * ", " / "};
    switch (pick(8)) {
      case 0: return call(kUnary[pick(sizeof kUnary / sizeof kUnary[0])], a);
      case 1:
      case 2: return call(kBinary[pick(sizeof kBinary / sizeof kBinary[0])], a, scalar(depth - 1));
      case 3: return "(" + a + kInfix[pick(4)] + scalar(depth - 1) + ")";
      case 4: return call("pow", a, pick(2) ? constant() : "-" + size());  // negative and zero exponents
      case 5: return "clamp(" + a + ", " + scalar(depth - 1) + ", " + scalar(depth - 1) + ")";
      case 6: return "mix(" + a + ", " + scalar(depth - 1) + ", " + scalar(depth - 1) + ")";
      default: return "smoothstep(" + scalar(depth - 1) + ", " + scalar(depth - 1) + ", " + a + ")";
    }
  }

  std::string vec3() { return "vec3(" + constant() + ", " + constant() + ", " + constant() + ")"; }

  std::string shape(int depth) {
    if (depth <= 0) return call("sphere", size());
    switch (pick(9)) {
      case 0: return call("sphere", size());
      case 1: return "box(vec3(" + size() + ", " + size() + ", " + size() + "))";
      case 2: return call("torus", size(), size());
      case 3: return call("union", shape(depth - 1), shape(depth - 1));
      case 4: return call(pick(2) ? "intersect" : "subtract", shape(depth - 1), shape(depth - 1));
      case 5: return "smooth_union(" + shape(depth - 1) + ", " + shape(depth - 1) + ", " + size() + ")";
      case 6: return call("translate", shape(depth - 1), vec3());
      case 7: return call("rotate_y", shape(depth - 1), scalar(1));
      default: return "(" + scalar(depth) + ")";
    }
  }
};

}  // namespace sdf::test
