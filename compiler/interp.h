// Interpreter: evaluates a tape over batches of points.
//
// Structure of arrays: each instruction runs one tight loop over a batch of up
// to kBatch points, so the compiler vectorises the arithmetic. T = float
// matches GLSL (denormals are flushed to zero while it runs, as on llvmpipe);
// T = double is the reference. An Evaluator owns its register file: use one
// per thread.
#pragma once
#include <cstddef>
#include <vector>

#include "tape.h"

namespace sdf {

template <class T>
class Evaluator {
 public:
  static constexpr size_t kBatch = 256;

  explicit Evaluator(const Tape& tape);

  void set_time(double t) { time_ = t; }
  // Sets param `index` (as numbered in the Scene); params default to 0.
  void set_param(size_t index, double value);

  // The tape's first result at n points given as three arrays; writes n
  // values to out.
  void eval(const T* x, const T* y, const T* z, size_t n, T* out);
  // Every result of the tape: n values of result k to outs[k].
  void eval_all(const T* x, const T* y, const T* z, size_t n, T* const* outs);
  T eval_one(T x, T y, T z);

 private:
  void fill_uniforms();
  void run_batch(size_t n);

  const Tape& tape_;
  std::vector<T> regs_;
  std::vector<double> params_;
  double time_ = 0;
};

extern template class Evaluator<float>;
extern template class Evaluator<double>;

}  // namespace sdf
