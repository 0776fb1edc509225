// The AVX2 build of the interpreter's batch loop (see interp_kernel.h); the
// CMakeLists.txt gives this file alone -march=x86-64-v3. interp.cpp calls it
// only when the CPU reports AVX2 (and FMA, which x86-64-v3 also enables).
#define SDFC_KERNEL_NS avx2
#define SDFC_KERNEL_ATTR [[gnu::flatten]]
#include "interp_kernel.h"
