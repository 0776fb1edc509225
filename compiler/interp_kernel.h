// The interpreter's batch loop, written once and compiled twice: by
// interp.cpp for baseline x86-64 (namespace sdf::portable) and by
// interp_avx2.cpp with -march=x86-64-v3 (namespace sdf::avx2). Include it
// only from those two files, with SDFC_KERNEL_NS naming the namespace.
//
// Both builds run the same IEEE operation per op (the library keeps
// -ffp-contract=off -fno-fast-math, so no FMA contraction and no vector libm):
// their results are the same bits. The kernel is flattened so that every
// inline helper it calls (ops.h, <cmath>) is inlined into it: an out-of-line
// copy compiled for AVX2 would be a weak symbol that the linker could pick for
// the portable callers too (interp_dispatch_test checks the AVX2 object).
// The portable build needs no flattening and keeps GCC's own inlining.
#pragma once
#ifndef SDFC_KERNEL_NS
#error "define SDFC_KERNEL_NS before including interp_kernel.h"
#endif
#include <cmath>
#include <cstddef>
#include <limits>

#include "interp.h"
#include "tape.h"

#ifndef SDFC_KERNEL_ATTR
#define SDFC_KERNEL_ATTR
#endif

namespace sdf::SDFC_KERNEL_NS {

// cpu::length over a batch, the same bits: its plain formula for every lane
// (a loop the compiler vectorises), and the whole formula lane by lane only
// when some lane's sum of squares is outside the plain formula's range and
// its operands are not all 0 (a box's outside part is 0 at every point
// inside it; cpu::length gives sqrt(0) there too). out may be one of the
// operands: it is written last.
template <class T>
SDFC_KERNEL_ATTR inline void length_batch(const T* pa, const T* pb, const T* pc, T* out, size_t n) {
  constexpr T lo = std::numeric_limits<T>::min() * T(67108864.0), hi = std::numeric_limits<T>::max();
  T plain[Evaluator<T>::kBatch];
  unsigned other = 0;  // an integer or-reduction, without branches, so the loop vectorises
  for (size_t i = 0; i < n; ++i) {
    T a = pa[i], b = pb[i], c = pc[i];
    T s = a * a + b * b + c * c;
    unsigned in_range = unsigned(s >= lo) & unsigned(s <= hi);
    unsigned zero = unsigned(a == T(0)) & unsigned(b == T(0)) & unsigned(c == T(0));
    other |= (in_range | zero) ^ 1u;
    plain[i] = std::sqrt(s);
  }
  if (!other) {
    for (size_t i = 0; i < n; ++i) out[i] = plain[i];
    return;
  }
  for (size_t i = 0; i < n; ++i) plain[i] = cpu::length(pa[i], pb[i], pc[i]);
  for (size_t i = 0; i < n; ++i) out[i] = plain[i];
}

// Runs the tape's code over n <= kBatch points; register r occupies
// regs[r * kBatch, r * kBatch + n).
// The one natural switch of the interpreter: one loop per op, expanded from
// the CPU column of ops.def. No default: -Werror=switch catches a missing op.
template <class T>
SDFC_KERNEL_ATTR void run_code(const Instr* code, size_t count, T* regs, size_t n) {
  constexpr size_t batch = Evaluator<T>::kBatch;
  for (const Instr* in = code; in != code + count; ++in) {
    T* __restrict out = regs + in->out * batch;
    const T* pa = regs + in->a * batch;
    const T* pb = regs + in->b * batch;
    const T* pc = regs + in->c * batch;
    switch (in->op) {
#define LEAF(name, str) case Op::name: break;
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range) \
  case Op::name:                                 \
    if (Op::name == Op::Length) {                \
      length_batch(pa, pb, pc, out, n);          \
      break;                                     \
    }                                            \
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

template void run_code<float>(const Instr*, size_t, float*, size_t);
template void run_code<double>(const Instr*, size_t, double*, size_t);

}  // namespace sdf::SDFC_KERNEL_NS
