#include "interp.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#define SDFC_KERNEL_NS portable
#include "interp_kernel.h"
#undef SDFC_KERNEL_NS
#undef SDFC_KERNEL_ATTR

namespace sdf {

#if SDFC_HAVE_AVX2
namespace avx2 {
template <class T> void run_code(const Instr* code, size_t count, T* regs, size_t n);
extern template void run_code<float>(const Instr*, size_t, float*, size_t);
extern template void run_code<double>(const Instr*, size_t, double*, size_t);
}  // namespace avx2
namespace avx512 {
template <class T> void run_code(const Instr* code, size_t count, T* regs, size_t n);
extern template void run_code<float>(const Instr*, size_t, float*, size_t);
extern template void run_code<double>(const Instr*, size_t, double*, size_t);
}  // namespace avx512
#endif

namespace {

bool env_set(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

}  // namespace

bool isa_supported(Isa isa) {
  switch (isa) {
    case Isa::Portable: return true;
    case Isa::Avx2:
#if SDFC_HAVE_AVX2
      __builtin_cpu_init();  // may run before libgcc's constructor does
#if defined(__clang__)  // clang (the fuzz build) knows the features, not the level
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
             __builtin_cpu_supports("bmi2");
#else
      return __builtin_cpu_supports("x86-64-v3");
#endif
#else
      return false;
#endif
    case Isa::Avx512:
#if SDFC_HAVE_AVX2
      __builtin_cpu_init();
#if defined(__clang__)
      return isa_supported(Isa::Avx2) && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl");
#else
      return __builtin_cpu_supports("x86-64-v4");
#endif
#else
      return false;
#endif
  }
  return false;
}

Isa default_isa() {
  static const Isa isa = [] {
    if (env_set("SDFC_NO_AVX2")) return Isa::Portable;
    if (!env_set("SDFC_NO_AVX512") && isa_supported(Isa::Avx512)) return Isa::Avx512;
    return isa_supported(Isa::Avx2) ? Isa::Avx2 : Isa::Portable;
  }();
  return isa;
}

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::Portable: return "portable";
    case Isa::Avx2: return "avx2";
    case Isa::Avx512: return "avx512";
  }
  return "?";
}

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
  frame_stale_ |= !(params_[index] == value);
  params_[index] = value;
}

// In double, outside the float interpreter's flush-to-zero (a host computes
// the shader's hoisted uniforms the same way).
template <class T>
void Evaluator<T>::run_frame() {
  if (!tape_.frame || !frame_stale_) return;
  Evaluator<double> ev(*tape_.frame);
  ev.set_isa(isa_);
  ev.set_time(time_);
  for (size_t i = 0; i < params_.size(); ++i) ev.set_param(i, params_[i]);
  frame_values_.assign(tape_.frame->results.size(), 0.0);
  std::vector<double*> outs;
  for (double& v : frame_values_) outs.push_back(&v);
  double zero = 0;
  ev.eval_all(&zero, &zero, &zero, 1, outs.data());
  frame_stale_ = false;
}

template <class T>
void Evaluator<T>::fill_uniforms(const Tape& tape, size_t lanes) {
  auto fill = [&](uint32_t reg, double v) { std::fill_n(&regs_[reg * kBatch], lanes, static_cast<T>(v)); };
  for (auto [reg, value] : tape.constants) fill(reg, value);
  for (auto [reg, index] : tape.params) fill(reg, index < params_.size() ? params_[index] : 0.0);
  if (tape.reg_t) fill(tape.reg_t, time_);
  for (auto [reg, k] : tape.hoisted) fill(reg, frame_values_[k]);
}

template <class T>
void Evaluator<T>::set_isa(Isa isa) {
  if (!isa_supported(isa))
    throw std::logic_error(std::string("Evaluator::set_isa: this CPU cannot run the ") + isa_name(isa) + " build");
  isa_ = isa;
}

template <class T>
void Evaluator<T>::run_batch(const Tape& tape, size_t n) {
  const Instr* code = tape.code.data();
  size_t count = tape.code.size();
  switch (isa_) {
    case Isa::Portable: return portable::run_code(code, count, regs_.data(), n);
#if SDFC_HAVE_AVX2
    case Isa::Avx2: return avx2::run_code(code, count, regs_.data(), n);
    case Isa::Avx512: return avx512::run_code(code, count, regs_.data(), n);
#else
    case Isa::Avx2:  // not reached: isa_supported is false without these builds
    case Isa::Avx512: return portable::run_code(code, count, regs_.data(), n);
#endif
  }
}

template <class T>
void Evaluator<T>::eval(const T* x, const T* y, const T* z, size_t n, T* out) {
  T* outs[1] = {out};
  eval_all(x, y, z, n, outs);
}

template <class T>
void Evaluator<T>::eval_all(const T* x, const T* y, const T* z, size_t n, T* const* outs) {
  run_points(tape_, x, y, z, n, outs, tape_.results.size());
}

template <class T>
void Evaluator<T>::eval_derived(const Tape& d, const T* x, const T* y, const T* z, size_t n, T* out) {
  T* outs[1] = {out};
  run_points(d, x, y, z, n, outs, 1);
}

template <class T>
void Evaluator<T>::run_points(const Tape& tape, const T* x, const T* y, const T* z, size_t n, T* const* outs,
                              size_t results) {
  run_frame();
  FlushDenormals ftz(std::is_same_v<T, float>);
  if (regs_.size() < tape.num_regs * kBatch) regs_.resize(tape.num_regs * kBatch, T(0));
  fill_uniforms(tape, std::min(kBatch, n));
  for (size_t start = 0; start < n; start += kBatch) {
    size_t m = std::min(kBatch, n - start);
    if (tape.reg_x) std::memcpy(&regs_[tape.reg_x * kBatch], x + start, m * sizeof(T));
    if (tape.reg_y) std::memcpy(&regs_[tape.reg_y * kBatch], y + start, m * sizeof(T));
    if (tape.reg_z) std::memcpy(&regs_[tape.reg_z * kBatch], z + start, m * sizeof(T));
    run_batch(tape, m);
    for (size_t k = 0; k < results; ++k)
      std::memcpy(outs[k] + start, &regs_[tape.results[k] * kBatch], m * sizeof(T));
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
