// Core operations: the enum and properties expanded from ops.def, and the C++
// semantics of every operation, shared by the interpreter and the constant
// folder so that folding, evaluation and tests use one definition of each op.
#pragma once
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace sdf {

enum class Op : uint8_t {
#define LEAF(name, str) name,
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) name,
#include "ops.def"
#undef LEAF
#undef OP
};

// How an op's result relates to its exact value (ops.def explains each).
enum class Accuracy : uint8_t { Exact, Rounded, Libm, Composite };

struct OpInfo {
  const char* name;
  int arity;
  bool commutative;
  const char* glsl;  // nullptr for leaves
  bool leaf;
  Accuracy accuracy;  // Exact for leaves
  double gpu_ulps;    // the shader within max(gpu_abs, gpu_ulps * ulp) of the float interpreter
  double gpu_abs;
};

inline constexpr OpInfo kOpInfo[] = {
#define LEAF(name, str) {str, 0, false, nullptr, true, Accuracy::Exact, 0, 0},
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) \
  {str, arity, comm, glsl, false, Accuracy::acc, ulps, abs_tol},
#include "ops.def"
#undef LEAF
#undef OP
};
inline constexpr int kOpCount = sizeof(kOpInfo) / sizeof(kOpInfo[0]);
static_assert(kOpCount == static_cast<int>(Op::RepeatCell) + 1, "ops.def and the Op enum disagree");
static_assert(kOpCount <= 256, "Op is stored in a byte");

inline const OpInfo& op_info(Op op) { return kOpInfo[static_cast<int>(op)]; }

namespace cpu {

template <class T> inline T min(T a, T b) {
  T r = b < a ? b : a;
  return a != a ? b : r;
}
template <class T> inline T max(T a, T b) {
  T r = b > a ? b : a;
  return a != a ? b : r;
}
template <class T> inline T sign(T a) { return a > T(0) ? T(1) : (a < T(0) ? T(-1) : T(0)); }
template <class T> inline T fract(T a) { return a - std::floor(a); }
template <class T> inline T mod(T a, T b) { return a - b * std::floor(a / b); }
// A float denormal as the zero of its sign, as the float interpreter's
// arithmetic (DAZ) and llvmpipe take it; glibc's float libm reads its
// operand's bits and so would see the denormal. Doubles pass unchanged.
template <class T> inline T daz(T a) {
  if constexpr (sizeof(T) == sizeof(float)) return std::fabs(a) < std::numeric_limits<T>::min() ? a * T(0) : a;
  return a;
}
template <class T> inline T pow(T a, T b) {
  a = daz(a), b = daz(b);
  return a < T(0) ? std::numeric_limits<T>::quiet_NaN() : std::pow(a, b);
}
template <class T> inline T atan2(T y, T x) {
  y = daz(y), x = daz(x);
  return (x == T(0) && y == T(0)) ? T(0) : std::atan2(y, x);
}
template <class T> inline T step(T edge, T x) { return x < edge ? T(0) : T(1); }
// Comparisons give 1 or 0, and 0 (false) when either operand is NaN.
template <class T> inline T less(T a, T b) { return a < b ? T(1) : T(0); }
template <class T> inline T less_eq(T a, T b) { return a <= b ? T(1) : T(0); }
template <class T> inline T equal(T a, T b) { return a == b ? T(1) : T(0); }
// a where c is not 0 (a NaN c included), else b.
template <class T> inline T select(T c, T a, T b) { return c != T(0) ? a : b; }

// Powers of two around |m|: down = 2^-e and up = 2^e with 2^e <= m < 2^(e+1)
// (a NaN, infinite, zero or denormal m is clamped to an exponent whose
// powers are both normal). Made from the exponent bits: exact, no branch.
inline void exponent_scales(float m, float& down, float& up) {
  uint32_t e = (std::bit_cast<uint32_t>(m) >> 23) & 0xffu;
  e = e < 1u ? 1u : e > 253u ? 253u : e;
  down = std::bit_cast<float>((254u - e) << 23);
  up = std::bit_cast<float>(e << 23);
}
inline void exponent_scales(double m, double& down, double& up) {
  uint64_t e = (std::bit_cast<uint64_t>(m) >> 52) & 0x7ffu;
  e = e < 1u ? 1u : e > 2045u ? 2045u : e;
  down = std::bit_cast<double>((2046u - e) << 52);
  up = std::bit_cast<double>(e << 52);
}

// The Euclidean length of (a, b, c) (ops.def): the operands scaled by a
// power of two that brings the largest to [1, 2), squared and summed, the
// root scaled back. Scaling by a power of two is exact, so wherever the plain
// sqrt(a*a + b*b + c*c) neither overflows nor underflows this gives its very
// bits; elsewhere it is still right to a few ULP, as hypot is. No branch, so
// it vectorises; a NaN operand gives the one quiet NaN.
template <class T> inline T length(T a, T b, T c) {
  T m = max(max(std::fabs(a), std::fabs(b)), std::fabs(c));
  T down, up;
  exponent_scales(m, down, up);
  T x = a * down, y = b * down, z = c * down;
  T r = std::sqrt(x * x + y * y + z * z) * up;
  return r == r ? r : std::numeric_limits<T>::quiet_NaN();
}
// The index n of the copy of p nearest the origin under repetition with
// period c (ops.def): x = p / c rounded once, then n = floor(x), plus 1 where
// x - floor(x) (exact) is at least 1/2, so a tie goes up and a whole x is
// itself (floor(x + 0.5) would round x + 0.5 again: to even at odd x in
// [2^23, 2^24), to 1 at x = 0.5 - 2^-25). 0 where |c| is below the smallest
// normal float (0 and denormals: no repetition, in float and double alike).
template <class T> inline T repeat_cell(T p, T c) {
  T x = p / c, n = std::floor(x);
  n = x - n >= T(0.5) ? n + T(1) : n;
  return std::fabs(c) < T(std::numeric_limits<float>::min()) ? T(0) : n;
}
// The copy of p nearest the origin: p - c n with n = repeat_cell(p, c); p
// itself in the origin's copy (n = 0) and without repetition, so no period
// loses it.
template <class T> inline T repeat(T p, T c) {
  T n = repeat_cell(p, c);
  return n == T(0) ? p : p - c * n;
}

// The lattice hash of noise: the float bits of a lattice coordinate (with -0
// taken as +0), mixed with integer multiplies, xors and shifts (lowbias32).
inline uint32_t lattice_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u == 0x80000000u ? 0u : u;
}
// lowbias32, the integer finaliser both hashes mix with.
inline uint32_t lowbias32(uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}
inline uint32_t hash3(uint32_t x, uint32_t y, uint32_t z) {
  return lowbias32((x * 0x8da6b343u) ^ (y * 0xd8163841u) ^ (z * 0xcb1ab31fu));
}
// A corner value in [-1, 1): exact in float and double alike.
template <class T> inline T corner(uint32_t bx, uint32_t by, uint32_t bz) {
  return T(hash3(bx, by, bz) >> 8) * T(1.0 / 16777216.0) * T(2) - T(1);
}

// hash (ops.def): the float bits of each operand, -0 and denormals taken as
// +0 (so FTZ or not, every backend hashes the same word) and every NaN as one,
// folded in one at a time by lowbias32 (the bits of small whole numbers sit in
// the top of the word, so each word is mixed before the next comes in); the
// top 24 bits scaled to [0, 1): exact in float and double alike.
inline uint32_t hash_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  if ((u & 0x7f800000u) == 0u) return 0u;
  return (u & 0x7fffffffu) > 0x7f800000u ? 0x7fc00000u : u;
}
template <class T> inline T hash(T a, T b, T c) {
  uint32_t h = lowbias32(hash_bits(static_cast<float>(a)) ^ 0x9e3779b9u);
  h = lowbias32(h ^ hash_bits(static_cast<float>(b)));
  h = lowbias32(h ^ hash_bits(static_cast<float>(c)));
  return T(h >> 8) * T(1.0 / 16777216.0);
}

// Value noise: trilinear interpolation of hashed corner values with a cubic
// fade, in [-1, 1]. Lattice coordinates are hashed as floats, so the hash is
// the same for T = float and T = double wherever |x| < 2^24.
template <class T> inline T noise(T x, T y, T z) {
  T fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  T ux = x - fx, uy = y - fy, uz = z - fz;
  T sx = ux * ux * (T(3) - T(2) * ux);
  T sy = uy * uy * (T(3) - T(2) * uy);
  T sz = uz * uz * (T(3) - T(2) * uz);
  uint32_t x0 = lattice_bits(static_cast<float>(fx)), x1 = lattice_bits(static_cast<float>(fx + T(1)));
  uint32_t y0 = lattice_bits(static_cast<float>(fy)), y1 = lattice_bits(static_cast<float>(fy + T(1)));
  uint32_t z0 = lattice_bits(static_cast<float>(fz)), z1 = lattice_bits(static_cast<float>(fz + T(1)));
  auto lerp = [](T a, T b, T s) { return a + (b - a) * s; };
  T a = lerp(corner<T>(x0, y0, z0), corner<T>(x1, y0, z0), sx);
  T b = lerp(corner<T>(x0, y1, z0), corner<T>(x1, y1, z0), sx);
  T c = lerp(corner<T>(x0, y0, z1), corner<T>(x1, y0, z1), sx);
  T d = lerp(corner<T>(x0, y1, z1), corner<T>(x1, y1, z1), sx);
  return lerp(lerp(a, b, sy), lerp(c, d, sy), sz);
}

// corner (ops.def): noise's corner value at the lattice point (a, b, c),
// each coordinate's float bits read as hash reads them.
template <class T> inline T noise_corner(T a, T b, T c) {
  return corner<T>(hash_bits(static_cast<float>(a)), hash_bits(static_cast<float>(b)), hash_bits(static_cast<float>(c)));
}

}  // namespace cpu

// Whether the op's GPU tolerance (ops.def) applies at these operands.
inline bool in_gpu_domain(Op op, double a, double b, double c) {
  (void)a;
  (void)b;
  (void)c;
  if (std::isnan(a) || std::isnan(b) || std::isnan(c) || std::isinf(a) || std::isinf(b) || std::isinf(c)) return false;
  switch (op) {
#define LEAF(name, str) case Op::name: return true;
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) \
  case Op::name: return domain;
#include "ops.def"
#undef LEAF
#undef OP
  }
  return false;
}

// Applies one non-leaf op to scalar operands. Used by the constant folder;
// the interpreter expands the same expressions in its batch loops.
template <class T> T apply_op(Op op, T a, T b, T c) {
  (void)b;
  (void)c;
  switch (op) {
#define LEAF(name, str) case Op::name: return std::numeric_limits<T>::quiet_NaN();
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) \
  case Op::name: return static_cast<T>(expr);
#include "ops.def"
#undef LEAF
#undef OP
  }
  return std::numeric_limits<T>::quiet_NaN();
}

}  // namespace sdf
