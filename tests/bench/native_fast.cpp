// The native twin of examples/columns.sdf built -O3 -march=native
// -fno-math-errno (tests/CMakeLists.txt): sdfc_native_bench's second native.
#define SDFC_NATIVE_NS native_fast
#include "native_columns.h"

namespace sdf::native_fast {

void columns_at(const float* x, const float* y, const float* z, size_t n, float* out) { columns(x, y, z, n, out); }

}  // namespace sdf::native_fast
