// Shader budget: an emitted shader -> its size, the time llvmpipe is expected
// to take to compile it, and whether that is within the budget.
//
// Takes a Scene and the GlslShader emitted from it; gives ShaderSize (IR
// nodes, lines of map(), lines, bytes) and a BudgetCheck against a soft and
// a hard limit on the lines of map() once its helpers are inlined. llvmpipe (Mesa's software rasterizer,
// what renders where there is no GPU) inlines every function, so each call
// of map() in the template is a full copy, and its cold compile (the GLSL
// front end at link, LLVM's JIT at the first draw) grows faster than
// linearly with the inlined map(): tests/bench/compile_bench.cpp measures it and fits
// the curve below, t = kBaseSeconds + kCoefficient * map_calls * inlined_lines^kExponent
// (linear in the copies: with six normal taps inlined, a probe, one call,
// took 0.71 s where the render, 7, took 5.7 s, and the gradient probe, 7,
// 5.1 s; the render now calls map() twice, the march and the normal's loop).
// The budget is policy on that curve: above kSoftInlinedLines (about 2 s) sdfc
// warns; above kHardInlinedLines (about a minute) render and probe refuse the
// scene before making a GL context. The limits are on inlined lines because
// they predicted the measured time best across unions, smooth-union chains
// and noise-heavy scenes (within 34% against 126-131% for IR nodes, lines of
// map(), shader lines or bytes: one noise() call is one line of map() but
// some 100 statements once inlined; BENCHMARKS.md). A hardware driver compiles
// far faster; the budget is for the worst case sdfc is run on.
//
// The constants were measured with compiler/glsl/march.glsl (now render/march.glsl) as of this
// module's commit: a template that calls map() a different number of times
// moves the curve, so rerun the benchmark when it changes.
#pragma once
#include <cstddef>
#include <string>

#include "checker.h"
#include "glsl.h"

namespace sdf {

// The call sites of map() the limits below are stated for: the render
// shader's at its default settings (render::kMarchMapCalls; a test checks
// they agree).
inline constexpr size_t kRenderMapCalls = 2;

struct ShaderSize {
  size_t nodes = 0;           // IR nodes of the scene (after compaction)
  size_t map_lines = 0;       // SSA lines of map(): one per non-leaf IR node
  size_t inlined_lines = 0;  // lines of map() with each helper call counted as its inlined statements
  size_t map_calls = kRenderMapCalls;  // call sites of map() in the shader, each a full copy once inlined
  size_t lines = 0;           // lines of the whole shader
  size_t bytes = 0;
};

// map_calls is the shader main's (ShaderMain::map_calls).
ShaderSize measure_shader(const Scene& scene, const GlslShader& shader);

// The fitted curve, from tests/bench/compile_bench.cpp on llvmpipe (LLVM 15,
// 2 cores), process CPU seconds for a cold compile and first draw.
// The exponent is the slope of the largest sizes (unions of spheres 1.8-1.9,
// fbm-heavy scenes 1.2-2.0); the coefficient matches the steepest shape, a
// union of 1,000 spheres (10,997 lines, 12 s in a render), so the estimate
// errs towards warning for the others (smooth-union chains and fbm compile
// 2-4x faster than it says). A least-squares fit over every shape gives
// 1.58e-7, which under-estimates the large unions by 2x.
inline constexpr double kBaseSeconds = 0.1;
inline constexpr double kCoefficient = 3.3e-7;  // per copy of map()
inline constexpr double kExponent = 1.8;
double estimated_compile_seconds(const ShaderSize& size);
// The estimate for a render shader whose map() has this many inlined lines:
// the limits below are in these terms, so a shader with fewer copies of
// map() (a probe) may have more lines for the same time.
double render_seconds_at(size_t inlined_lines);

// The budget on inlined lines of map(): the soft limit is fixed (it says how long
// the compile will take, whatever the policy); the hard one is the
// --shader-budget flag, 0 for no limit.
// 3,900 lines: about 2 s; 26,000: about 60 s in a render (a measured union
// of 1,000 spheres, 10,997 lines, took 12 s; the slope of that shape puts
// 26,000 lines at about 65 s).
inline constexpr size_t kSoftInlinedLines = 3900;
inline constexpr size_t kHardInlinedLines = 26000;

enum class BudgetVerdict { Within, OverSoft, OverHard };

struct BudgetCheck {
  BudgetVerdict verdict = BudgetVerdict::Within;
  ShaderSize size;
  double estimate_s = 0;
  size_t hard_limit = kHardInlinedLines;  // 0: none
};

BudgetCheck check_shader_budget(const ShaderSize& size, size_t hard_limit = kHardInlinedLines);

// The warning above the soft limit, the error above the hard one (without
// the "sdfc: error: " prefix), and the progress line shown while a shader
// expected to take more than kProgressSeconds compiles.
inline constexpr double kProgressSeconds = 1.0;
std::string budget_warning(const BudgetCheck& check);
std::string budget_error(const BudgetCheck& check);
std::string compile_progress(const BudgetCheck& check);
// "12 s", "3.5 minutes", "2.1 hours".
std::string describe_seconds(double s);

}  // namespace sdf
