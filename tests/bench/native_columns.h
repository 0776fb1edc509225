// The native twin of examples/columns.sdf: the same field written by hand as
// plain C++, as one would without sdfc (Quilez's formulas: a capped cylinder
// and two round boxes smooth-unioned into a column, four columns, a floor).
// sdfc_native_bench compiles it -O3 -march=native (native_bench.cpp, namespace
// sdf::native) and once more with -fno-math-errno too (native_fast.cpp,
// sdf::native_fast: the flag that lets GCC vectorise sqrt), and races the
// interpreter against both at the same points; they must agree with the
// interpreter to a few float ULP of the distance (the bench prints the
// largest difference). Include it with SDFC_NATIVE_NS naming the namespace,
// so that the two builds' inline functions stay apart.
#pragma once
#ifndef SDFC_NATIVE_NS
#error "define SDFC_NATIVE_NS before including native_columns.h"
#endif
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace sdf::SDFC_NATIVE_NS {

inline float length3(float x, float y, float z) { return std::sqrt(x * x + y * y + z * z); }

// capped_cylinder(r, h): radius r around the y axis, from -h to h.
inline float capped_cylinder(float x, float y, float z, float r, float h) {
  float dx = std::sqrt(x * x + z * z) - r, dy = std::fabs(y) - h;
  return length3(std::max(dx, 0.f), std::max(dy, 0.f), 0.f) + std::min(std::max(dx, dy), 0.f);
}

// round_box(b, r): a box of half size b with edges rounded by r.
inline float round_box(float x, float y, float z, float bx, float by, float bz, float r) {
  float qx = std::fabs(x) - bx + r, qy = std::fabs(y) - by + r, qz = std::fabs(z) - bz + r;
  return length3(std::max(qx, 0.f), std::max(qy, 0.f), std::max(qz, 0.f)) +
         std::min(std::max(qx, std::max(qy, qz)), 0.f) - r;
}

// The polynomial smooth minimum of radius k.
inline float smooth_min(float a, float b, float k) {
  float h = std::max(k - std::fabs(a - b), 0.f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}

inline float column(float x, float y, float z) {
  float shaft = capped_cylinder(x, y, z, 0.08f, 1.0f);
  float top = round_box(x, y - 1.0f, z, 0.14f, 0.05f, 0.14f, 0.02f);
  float bottom = round_box(x, y + 1.0f, z, 0.14f, 0.05f, 0.14f, 0.02f);
  return smooth_min(smooth_min(shaft, top, 0.05f), bottom, 0.05f);
}

inline float columns(float x, float y, float z) {
  float four = std::min(std::min(column(x - 0.25f, y, z - 0.25f), column(x + 0.25f, y, z - 0.25f)),
                        std::min(column(x - 0.25f, y, z + 0.25f), column(x + 0.25f, y, z + 0.25f)));
  return std::min(four, y + 1.05f);
}

// The field at n points given as three arrays.
inline void columns(const float* x, const float* y, const float* z, size_t n, float* out) {
  for (size_t i = 0; i < n; ++i) out[i] = columns(x[i], y[i], z[i]);
}

}  // namespace sdf::SDFC_NATIVE_NS
