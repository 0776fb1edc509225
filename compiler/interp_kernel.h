// The interpreter's batch loop, written once and compiled three times: by
// interp.cpp for baseline x86-64 (namespace sdf::portable), by
// interp_avx2.cpp with -march=x86-64-v3 (namespace sdf::avx2) and by
// interp_avx512.cpp with -march=x86-64-v4 (namespace sdf::avx512). Include it
// only from those files, with SDFC_KERNEL_NS naming the namespace.
//
// All builds run the same IEEE operation per op (the library keeps
// -ffp-contract=off -fno-fast-math, so no FMA contraction and no vector libm):
// their results are the same bits. The kernel is flattened so that every
// inline helper it calls (ops.h, <cmath>) is inlined into it: an out-of-line
// copy compiled for AVX2 or AVX-512 would be a weak symbol that the linker could pick for
// the portable callers too (interp_dispatch_test checks both objects).
// The portable build needs no flattening and keeps GCC's own inlining.
#pragma once
#ifndef SDFC_KERNEL_NS
#error "define SDFC_KERNEL_NS before including interp_kernel.h"
#endif
#include <cstddef>

#include "interp.h"
#include "tape.h"

#ifndef SDFC_KERNEL_ATTR
#define SDFC_KERNEL_ATTR
#endif

namespace sdf::SDFC_KERNEL_NS {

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
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) \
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

template void run_code<float>(const Instr*, size_t, float*, size_t);
template void run_code<double>(const Instr*, size_t, double*, size_t);

}  // namespace sdf::SDFC_KERNEL_NS
