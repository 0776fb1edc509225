// GLSL helpers for the core ops whose GLSL built-in is not pinned down the
// way ops.def pins it. Each one is the very formula of the C++ helper of the
// same name in compiler/ops.h. The emitter copies only those a scene uses.
// Two spell out what the C++ gets from the C library: cpu::pow is C's pow for
// x >= 0, but GLSL leaves pow(0, y <= 0) undefined and llvmpipe's
// exp2(y * log2(x)) misses C at infinities and NaN, so sdf_pow takes each
// edge in C's order (x < 0, y = 0, x = 1, a NaN, x = +-0; a denormal x or y
// as the zero of its sign, as flushed) before the built-in; sdf_atan2 gives NaN for a NaN, which
// llvmpipe's atan turns into 0 or pi/2.
//@helper sdf_mod
float sdf_mod(float x, float y) { return x - y * floor(x / y); }
//@helper sdf_pow
float sdf_pow(float x, float y) {
  uint bx = floatBitsToUint(x), ax = bx & 0x7fffffffu, ay = floatBitsToUint(y) & 0x7fffffffu;
  bool zero = (ax & 0x7f800000u) == 0u, odd = ay < 0x4b800000u && fract(abs(y) * 0.5) == 0.5;
  if ((bx >> 31) != 0u && !zero && ax <= 0x7f800000u) return uintBitsToFloat(0x7fc00000u);
  if (ay < 0x00800000u || bx == 0x3f800000u) return 1.0;
  if (ax > 0x7f800000u || ay > 0x7f800000u) return uintBitsToFloat(0x7fc00000u);
  if (zero) return uintBitsToFloat((y < 0.0 ? 0x7f800000u : 0u) | (odd ? bx & 0x80000000u : 0u));
  return pow(x, y);
}
//@helper sdf_step
float sdf_step(float e, float x) {
  bool nan = (floatBitsToUint(e) & 0x7fffffffu) > 0x7f800000u || (floatBitsToUint(x) & 0x7fffffffu) > 0x7f800000u;
  return nan ? 1.0 : step(e, x);
}
//@helper sdf_atan2
float sdf_atan2(float y, float x) {
  bool nan = (floatBitsToUint(y) & 0x7fffffffu) > 0x7f800000u || (floatBitsToUint(x) & 0x7fffffffu) > 0x7f800000u;
  if (nan) return uintBitsToFloat(0x7fc00000u);
  return (x == 0.0 && y == 0.0) ? 0.0 : atan(y, x);
}
//@helper sdf_noise
uint sdf_lattice(float f) {
  uint u = floatBitsToUint(f);
  return u == 0x80000000u ? 0u : u;
}
uint sdf_hash3(uint x, uint y, uint z) {
  uint h = (x * 0x8da6b343u) ^ (y * 0xd8163841u) ^ (z * 0xcb1ab31fu);
  h ^= h >> 16u;
  h *= 0x7feb352du;
  h ^= h >> 15u;
  h *= 0x846ca68bu;
  h ^= h >> 16u;
  return h;
}
float sdf_corner(uint x, uint y, uint z) { return float(sdf_hash3(x, y, z) >> 8u) * (1.0 / 16777216.0) * 2.0 - 1.0; }
float sdf_lerp(float a, float b, float s) { return a + (b - a) * s; }
float sdf_noise(float x, float y, float z) {
  float fx = floor(x), fy = floor(y), fz = floor(z);
  float ux = x - fx, uy = y - fy, uz = z - fz;
  float sx = ux * ux * (3.0 - 2.0 * ux);
  float sy = uy * uy * (3.0 - 2.0 * uy);
  float sz = uz * uz * (3.0 - 2.0 * uz);
  uint x0 = sdf_lattice(fx), x1 = sdf_lattice(fx + 1.0);
  uint y0 = sdf_lattice(fy), y1 = sdf_lattice(fy + 1.0);
  uint z0 = sdf_lattice(fz), z1 = sdf_lattice(fz + 1.0);
  float a = sdf_lerp(sdf_corner(x0, y0, z0), sdf_corner(x1, y0, z0), sx);
  float b = sdf_lerp(sdf_corner(x0, y1, z0), sdf_corner(x1, y1, z0), sx);
  float c = sdf_lerp(sdf_corner(x0, y0, z1), sdf_corner(x1, y0, z1), sx);
  float d = sdf_lerp(sdf_corner(x0, y1, z1), sdf_corner(x1, y1, z1), sx);
  return sdf_lerp(sdf_lerp(a, b, sy), sdf_lerp(c, d, sy), sz);
}
//@helper sdf_noise_corner
uint sdf_corner_bits(float f) {
  uint u = floatBitsToUint(f);
  if ((u & 0x7f800000u) == 0u) return 0u;
  return (u & 0x7fffffffu) > 0x7f800000u ? 0x7fc00000u : u;
}
float sdf_noise_corner(float x, float y, float z) { return sdf_corner(sdf_corner_bits(x), sdf_corner_bits(y), sdf_corner_bits(z)); }
//@helper sdf_hash
uint sdf_hash_bits(float f) {
  uint u = floatBitsToUint(f);
  if ((u & 0x7f800000u) == 0u) return 0u;
  return (u & 0x7fffffffu) > 0x7f800000u ? 0x7fc00000u : u;
}
uint sdf_lowbias32(uint h) {
  h ^= h >> 16u;
  h *= 0x7feb352du;
  h ^= h >> 15u;
  h *= 0x846ca68bu;
  h ^= h >> 16u;
  return h;
}
float sdf_hash(float a, float b, float c) {
  uint h = sdf_lowbias32(sdf_hash_bits(a) ^ 0x9e3779b9u);
  h = sdf_lowbias32(h ^ sdf_hash_bits(b));
  h = sdf_lowbias32(h ^ sdf_hash_bits(c));
  return float(h >> 8u) * (1.0 / 16777216.0);
}
//@helper sdf_length
float sdf_length(float a, float b, float c) {
  float m = max(max(abs(a), abs(b)), abs(c));
  uint e = clamp((floatBitsToUint(m) >> 23) & 0xffu, 1u, 253u);
  float down = uintBitsToFloat((254u - e) << 23), up = uintBitsToFloat(e << 23);
  float x = a * down, y = b * down, z = c * down;
  return sqrt(x * x + y * y + z * z) * up;
}
//@helper sdf_repeat
float sdf_repeat(float p, float c) {
  float x = p / c, n = floor(x);
  n = (abs(c) < 1.17549435e-38) ? 0.0 : (x - n >= 0.5 ? n + 1.0 : n);
  return n == 0.0 ? p : p - c * n;
}
//@helper sdf_repeat_cell
float sdf_repeat_cell(float p, float c) {
  float x = p / c, n = floor(x);
  return (abs(c) < 1.17549435e-38) ? 0.0 : (x - n >= 0.5 ? n + 1.0 : n);
}
//@helper sdf_less
float sdf_less(float a, float b) {
  bool nan = (floatBitsToUint(a) & 0x7fffffffu) > 0x7f800000u || (floatBitsToUint(b) & 0x7fffffffu) > 0x7f800000u;
  return (!nan && a < b) ? 1.0 : 0.0;
}
//@helper sdf_lesseq
float sdf_lesseq(float a, float b) {
  bool nan = (floatBitsToUint(a) & 0x7fffffffu) > 0x7f800000u || (floatBitsToUint(b) & 0x7fffffffu) > 0x7f800000u;
  return (!nan && a <= b) ? 1.0 : 0.0;
}
//@helper sdf_equal
float sdf_equal(float a, float b) {
  bool nan = (floatBitsToUint(a) & 0x7fffffffu) > 0x7f800000u || (floatBitsToUint(b) & 0x7fffffffu) > 0x7f800000u;
  return (!nan && a == b) ? 1.0 : 0.0;
}
//@helper sdf_select
float sdf_select(float c, float a, float b) {
  bool nan = (floatBitsToUint(c) & 0x7fffffffu) > 0x7f800000u;
  return (nan || c != 0.0) ? a : b;
}
//@end
