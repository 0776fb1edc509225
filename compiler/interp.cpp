#include "interp.h"

#include <algorithm>
#include <cstring>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace sdf {
namespace {

// Flush-to-zero and denormals-are-zero while the float interpreter runs, as
// llvmpipe does; restored on exit.
class FlushDenormals {
 public:
#if defined(__SSE__)
  explicit FlushDenormals(bool on) : saved_(_mm_getcsr()), on_(on) {
    if (on_) _mm_setcsr(saved_ | 0x8040u);  // FTZ | DAZ
  }
  ~FlushDenormals() {
    if (on_) _mm_setcsr(saved_);
  }

 private:
  unsigned saved_;
  bool on_;
#else
  explicit FlushDenormals(bool) {}
#endif
};

}  // namespace

template <class T>
Evaluator<T>::Evaluator(const Tape& tape) : tape_(tape), regs_(tape.num_regs * kBatch, T(0)) {
  size_t max_index = 0;
  for (auto [reg, index] : tape.params) max_index = std::max<size_t>(max_index, index + 1);
  params_.assign(max_index, 0.0);
}

template <class T>
void Evaluator<T>::set_param(size_t index, double value) {
  if (index >= params_.size()) params_.resize(index + 1, 0.0);
  params_[index] = value;
}

template <class T>
void Evaluator<T>::fill_uniforms() {
  auto fill = [&](uint32_t reg, double v) { std::fill_n(&regs_[reg * kBatch], kBatch, static_cast<T>(v)); };
  for (auto [reg, value] : tape_.constants) fill(reg, value);
  for (auto [reg, index] : tape_.params) fill(reg, params_[index]);
  if (tape_.reg_t) fill(tape_.reg_t, time_);
}

// The one natural switch of the interpreter: one loop per op, expanded from
// the CPU column of ops.def. No default: -Werror=switch catches a missing op.
template <class T>
void Evaluator<T>::run_batch(size_t n) {
  T* regs = regs_.data();
  for (const Instr& in : tape_.code) {
    T* __restrict out = regs + in.out * kBatch;
    const T* pa = regs + in.a * kBatch;
    const T* pb = regs + in.b * kBatch;
    const T* pc = regs + in.c * kBatch;
    switch (in.op) {
#define LEAF(name, str) case Op::name: break;
#define OP(name, str, arity, comm, glsl, expr)   \
  case Op::name:                                 \
    for (size_t i = 0; i < n; ++i) {             \
      T a = pa[i], b = pb[i], c = pc[i];         \
      (void)b;                                   \
      (void)c;                                   \
      out[i] = static_cast<T>(expr);             \
    }                                            \
    break;
#include "ops.def"
#undef LEAF
#undef OP
    }
  }
}

template <class T>
void Evaluator<T>::eval(const T* x, const T* y, const T* z, size_t n, T* out) {
  T* outs[1] = {out};
  eval_all(x, y, z, n, outs);
}

template <class T>
void Evaluator<T>::eval_all(const T* x, const T* y, const T* z, size_t n, T* const* outs) {
  FlushDenormals ftz(std::is_same_v<T, float>);
  fill_uniforms();
  for (size_t start = 0; start < n; start += kBatch) {
    size_t m = std::min(kBatch, n - start);
    if (tape_.reg_x) std::memcpy(&regs_[tape_.reg_x * kBatch], x + start, m * sizeof(T));
    if (tape_.reg_y) std::memcpy(&regs_[tape_.reg_y * kBatch], y + start, m * sizeof(T));
    if (tape_.reg_z) std::memcpy(&regs_[tape_.reg_z * kBatch], z + start, m * sizeof(T));
    run_batch(m);
    for (size_t k = 0; k < tape_.results.size(); ++k)
      std::memcpy(outs[k] + start, &regs_[tape_.results[k] * kBatch], m * sizeof(T));
  }
}

template <class T>
T Evaluator<T>::eval_one(T x, T y, T z) {
  T out;
  eval(&x, &y, &z, 1, &out);
  return out;
}

template class Evaluator<float>;
template class Evaluator<double>;

}  // namespace sdf
