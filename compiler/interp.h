// Interpreter: evaluates a tape over batches of points.
//
// Structure of arrays: each instruction runs one tight loop over a batch of up
// to kBatch points, so the compiler vectorises the arithmetic. T = float
// matches GLSL (denormals are flushed to zero while it runs, as on llvmpipe);
// T = double is the reference. An Evaluator owns its register file: use one
// per thread. The tape's frame program (its hoisted nodes, hoist.h) runs in
// double whatever T, once after the time or a param changed; its values,
// rounded to T, fill their registers as a param's do, so the float
// interpreter sees the very values a shader gets as uniforms.
//
// The batch loop is compiled three times, for baseline x86-64, for AVX2
// (x86-64-v3) and for AVX-512 (x86-64-v4), and the best the CPU runs is
// chosen at run time; all give the same bits (no FMA contraction, the same
// scalar libm calls), so the choice changes speed only.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tape.h"

namespace sdf {

// A build of the interpreter's batch loop.
enum class Isa : uint8_t { Portable, Avx2, Avx512 };

// Whether this CPU can run `isa`: Portable always; Avx2 when the CPU and OS
// support x86-64-v3 (AVX2, FMA, BMI2) and the binary was built with it;
// Avx512 likewise for x86-64-v4 (AVX-512 F, BW, CD, DQ, VL).
bool isa_supported(Isa isa);
// The build a new Evaluator runs: the widest supported, unless the
// environment says otherwise when first asked: SDFC_NO_AVX2 (set to anything
// but "" or "0") forces Portable for the whole process, SDFC_NO_AVX512 rules
// out Avx512 alone.
Isa default_isa();
// "portable", "avx2", "avx512".
const char* isa_name(Isa isa);

template <class T>
class Evaluator {
 public:
  static constexpr size_t kBatch = 256;

  explicit Evaluator(const Tape& tape);

  void set_time(double t) {
    frame_stale_ |= !(t == time_);
    time_ = t;
  }
  // Sets param `index` (as numbered in the Scene); params default to 0.
  void set_param(size_t index, double value);
  // Every param at once, by index (Scene::param_defaults, a frame's params).
  void set_params(const std::vector<double>& values) {
    for (size_t i = 0; i < values.size(); ++i) set_param(i, values[i]);
  }

  // The tape's first result at n points given as three arrays; writes n
  // values to out.
  void eval(const T* x, const T* y, const T* z, size_t n, T* out);
  // Every result of the tape: n values of result k to outs[k].
  void eval_all(const T* x, const T* y, const T* z, size_t n, T* const* outs);
  T eval_one(T x, T y, T z);

  // A tape derived from this one (prune.h: the same params, time and frame
  // program) in place of it, at n points: its first result to out. The
  // register file grows to fit; the uniforms fill only the lanes used.
  void eval_derived(const Tape& derived, const T* x, const T* y, const T* z, size_t n, T* out);
  // The values of the uniform registers: params by index, the time, and the
  // frame program's results (run first if the time or a param changed).
  const std::vector<double>& params() const { return params_; }
  double time() const { return time_; }
  const std::vector<double>& frame_values() {
    run_frame();
    return frame_values_;
  }

  // Chooses the build of the batch loop; requires isa_supported(isa).
  void set_isa(Isa isa);
  Isa isa() const { return isa_; }

 private:
  // tape is tape_ or a derived tape (eval_derived): the uniform registers'
  // first `lanes` lanes, then n points in batches, its first `results`
  // results to outs.
  void fill_uniforms(const Tape& tape, size_t lanes);
  void run_frame();
  void run_batch(const Tape& tape, size_t n);
  void run_points(const Tape& tape, const T* x, const T* y, const T* z, size_t n, T* const* outs, size_t results);

  const Tape& tape_;
  std::vector<T> regs_;
  std::vector<double> params_;
  double time_ = 0;
  std::vector<double> frame_values_;  // the frame program's results
  bool frame_stale_ = true;
  Isa isa_ = default_isa();
};

extern template class Evaluator<float>;
extern template class Evaluator<double>;

}  // namespace sdf
