// The AVX-512 build of the interpreter's batch loop (see interp_kernel.h); the
// CMakeLists.txt gives this file alone -march=x86-64-v4 with 512-bit vectors.
// interp.cpp calls it only when the CPU reports x86-64-v4 (AVX-512 F, BW, CD,
// DQ, VL). The FP flags are the library's: no FMA contraction, the same bits.
#define SDFC_KERNEL_NS avx512
#define SDFC_KERNEL_ATTR [[gnu::flatten]]
#include "interp_kernel.h"
