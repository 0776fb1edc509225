// The per-ray steps of march.glsl in C++, for the CPU renderer (cpu.cpp).
//
// Each function here is the GLSL function of the same name (sdf_ dropped),
// with the same operations in the same order, over a scalar T: float, the
// shader's arithmetic, so that the CPU image matches the shader's; or
// double, the renderer's reference (RenderSettings::precision). The field is
// evaluated by the caller, in packets, and handed in. GLSL's min, max and
// clamp return the operand that is not NaN (llvmpipe), as fmin and fmax do.
//
// Where the float path copies llvmpipe, the double path takes the double
// equivalent: the normal's step never falls below four ulps of the hit
// point's largest coordinate (4.8e-7 in float, 8.9e-16 = 4 * 2^-52 in
// double); not_finite tests the exponent bits of the type (0x7f800000 or
// 0x7ff0000000000000); and nothing is flushed to zero in double (the float
// interpreter flushes denormals as llvmpipe does, Evaluator<double> keeps
// them). Every constant is written once as T(c); for float each is the
// very float of the literal cf the shader has (0.5, 0.001, 4.8e-7: no
// double rounding), so the float images are unchanged. The steps view's
// heat map and legend stay in float in both: they colour step counts.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "shader.h"

namespace sdf::render::steps {

template <class T>
struct Vec {
  T x = 0, y = 0, z = 0;
  T& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
};
template <class T> Vec<T> operator+(Vec<T> a, Vec<T> b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T> Vec<T> operator-(Vec<T> a, Vec<T> b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class T> Vec<T> operator-(Vec<T> a) { return {-a.x, -a.y, -a.z}; }
template <class T> Vec<T> operator*(Vec<T> a, Vec<T> b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
template <class T> Vec<T> operator*(Vec<T> a, std::type_identity_t<T> k) { return {a.x * k, a.y * k, a.z * k}; }
template <class T> Vec<T> operator*(std::type_identity_t<T> k, Vec<T> a) { return {k * a.x, k * a.y, k * a.z}; }
template <class T> Vec<T> operator/(Vec<T> a, std::type_identity_t<T> k) { return {a.x / k, a.y / k, a.z / k}; }
template <class T> Vec<T> v3(const Vec3Of<T>& a) { return {a[0], a[1], a[2]}; }

template <class T> T gmin(T a, T b) { return std::fmin(a, b); }
template <class T> T gmax(T a, T b) { return std::fmax(a, b); }
template <class T> T dot(Vec<T> a, Vec<T> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> T length(Vec<T> v) { return std::sqrt(dot(v, v)); }
template <class T> Vec<T> normalize(Vec<T> v) { return v / length(v); }
template <class T> T clamp01(T v) { return gmin(gmax(v, T(0)), T(1)); }
template <class T> Vec<T> mix(Vec<T> a, Vec<T> b, std::type_identity_t<T> f) { return a * (T(1) - f) + b * f; }
inline bool not_finite(float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  return (u & 0x7f800000u) == 0x7f800000u;
}
inline bool not_finite(double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  return (u & 0x7ff0000000000000u) == 0x7ff0000000000000u;
}
// Four ulps of 1 (the normal step's floor, relative to the coordinate).
template <class T> constexpr T kFourUlps = T(4.8e-7f);
template <> constexpr double kFourUlps<double> = 8.9e-16;

// The state of sdf_march's loop for one ray (r_prev: the previous step value).
template <class T>
struct Ray {
  T t = 0, t_prev = 0, r_prev = 0, s_prev = 0, omega = 1;
  T t_fail = 0, d_fail = -1, r_fail = -1;  // the accelerated march's last failed point: its distance and step value
  int i = 0, steps = 0, cls = 0;
};

// sdf_step: the step from t after step value v (method: RenderSettings's
// MarchMethod, as int).
template <class T>
T step_of(const Ray<T>& r, T v, const MarchValuesOf<T>& m, int i) {
  T s = v * m.step_scale;
  if (m.method == 1 && i > 0) {
    T rp = r.r_prev * m.step_scale;
    T num = r.s_prev - rp + s, den = r.s_prev + rp - s;
    T q = den > T(0.0) ? gmin(gmax(num / den, T(0.0)), T(2.0)) : T(2.0);
    return gmax(s * (T(1.0) + (r.omega - T(1.0)) * q), m.min_step);
  }
  return gmax(s * r.omega, m.min_step);
}

// One iteration of sdf_march's loop, d being the distance at ro + rd * t
// and v the step value there (sdf_field's x and y); false when the loop
// ends (break, or its bound).
template <class T>
bool march_step(Ray<T>& r, T d, T v, const MarchValuesOf<T>& m, int max_steps) {
  int i = r.i++;
  r.steps = i + 1;
  if (not_finite(d) || not_finite(v)) {
    r.cls |= kPixelNonFinite;
    return false;
  }
  if (i == 0 && d < T(0.0)) r.cls |= kPixelInside;
  T plain_prev = gmax(r.r_prev * m.step_scale, m.min_step);
  if (r.omega > T(1.0) && i > 0 && r.s_prev > plain_prev &&
      (v < T(0.0) || (std::fabs(r.r_prev) + std::fabs(v)) * m.step_scale < r.s_prev)) {
    if (m.method == 1) r.t_fail = r.t, r.d_fail = d, r.r_fail = v;
    else r.omega = T(1.0);
    r.s_prev = plain_prev;
    r.t = r.t_prev + r.s_prev;
    return r.i < max_steps;
  }
  T eps = m.hit_eps * gmax(r.t, m.hit_floor);
  if (d < eps) {
    r.cls |= kPixelHit;
    if (i > 0 && d < -eps) r.cls |= kPixelOvershoot;
    return false;
  }
  if (m.method == 1 && r.r_fail > T(0.0) && r.t < r.t_fail && (v + r.r_fail) * m.step_scale >= r.t_fail - r.t) {
    r.t_prev = r.t;
    r.r_prev = v;
    r.s_prev = r.t_fail - r.t;
    r.t = r.t_fail;
    d = r.d_fail;
    v = r.r_fail;
    r.d_fail = T(-1.0), r.r_fail = T(-1.0);
    eps = m.hit_eps * gmax(r.t, m.hit_floor);
    if (d < eps) {
      r.cls |= kPixelHit;
      return false;
    }
  }
  T s = step_of(r, v, m, i);
  r.t_prev = r.t;
  r.r_prev = v;
  r.s_prev = s;
  r.t = r.t + s;
  if (r.t > m.far) return false;
  return r.i < max_steps;
}

template <class T>
void march_finish(Ray<T>& r, const MarchValuesOf<T>& m) {
  if ((r.cls & (kPixelHit | kPixelNonFinite)) == 0 && r.t <= m.far) r.cls |= kPixelOutOfSteps;
}

template <class T>
Vec<T> tap(int i, int taps) {
  if (taps == 4)
    return Vec<T>{static_cast<T>(((i + 3) >> 1) & 1), static_cast<T>((i >> 1) & 1), static_cast<T>(i & 1)} *
               T(2.0) -
           Vec<T>{T(1.0), T(1.0), T(1.0)};
  Vec<T> k;
  k[i >> 1] = (i & 1) == 0 ? T(1.0) : -T(1.0);
  return k;
}

template <class T>
T normal_step(Vec<T> p, T t, const MarchValuesOf<T>& m) {
  T a = gmax(gmax(std::fabs(p.x), std::fabs(p.y)), std::fabs(p.z)) + m.origin_scale;
  return gmax(m.normal_eps * gmax(t, T(1.0)), a * kFourUlps<T>);
}

template <class T>
Vec<T> finish_normal(Vec<T> g, Vec<T> rd) {
  T len = length(g);
  return len > T(0.0) ? g / len : -rd;
}

// sdf_bump after its loop: g the sum of tap(i) * bump(p + e * tap(i)).
template <class T>
Vec<T> bump_normal(Vec<T> g, Vec<T> n, T e) {
  g = g / (T(2.0) * e);
  Vec<T> b = n - (g - n * dot(g, n));
  return finish_normal(b, -n);
}

template <class T>
Vec<T> light_dir(const LightValues<T>& l, Vec<T> p, T& tmax, const MarchValuesOf<T>& m) {
  tmax = m.far;
  if (l.info[0] != T(1.0)) return v3(l.v);
  Vec<T> dl = v3(l.v) - p;
  tmax = length(dl);
  return dl / tmax;
}

// The material at a hit: the scene's roots or the default.
template <class T>
struct Mat {
  Vec<T> albedo;
  T ks = 0, rough = 0;
};

template <class T>
struct Surface {
  Vec<T> n, ns;
  T ao = 1;
  T sh[kMaxLights] = {1, 1, 1, 1, 1, 1, 1, 1};  // per light
};

// The lighting terms of one hit (for trace_pixel).
template <class T>
struct Terms {
  Vec<T> lin, spe;
  T shadow = 1;
  T dif[kMaxLights] = {};
};

template <class T>
Vec<T> sky(Vec<T> rd, const MarchValuesOf<T>& m) { return mix(v3(m.horizon), v3(m.sky), clamp01(rd.y * T(0.5) + T(0.5))); }

template <class T>
Vec<T> shade(Vec<T> p, Vec<T> rd, T t, const Surface<T>& s, const Mat<T>& mat, const MarchValuesOf<T>& m, bool specular,
             bool fog, T& shadow, Terms<T>* terms = nullptr) {
  T r2 = mat.rough * mat.rough;
  T shininess = gmax(T(2.0) / (r2 * r2) - T(2.0), T(1.0));
  Vec<T> lin, spe;
  shadow = T(1.0);
  for (size_t i = 0; i < m.lights.size(); ++i) {
    const LightValues<T>& l = m.lights[i];
    Vec<T> lc = v3(l.color);
    if (l.info[0] == T(2.0)) {
      T d = clamp01(T(0.5) + T(0.5) * dot(s.ns, v3(l.v))) * s.ao;
      lin = lin + lc * d;
      if (terms) terms->dif[i] = d;
      continue;
    }
    T tmax;
    Vec<T> ld = light_dir(l, p, tmax, m);
    T dif = clamp01(dot(s.ns, ld));
    T sh = s.sh[i];
    shadow *= sh;
    lin = lin + lc * (dif * sh);
    if (terms) terms->dif[i] = dif;
    if (specular) {
      Vec<T> hv = normalize(ld - rd);
      spe = spe + lc * (dif * sh * mat.ks * std::pow(clamp01(dot(s.ns, hv)), shininess));
    }
  }
  if (terms) terms->lin = lin, terms->spe = spe, terms->shadow = shadow;
  Vec<T> col = mat.albedo * lin + spe;
  if (fog) col = mix(col, v3(m.fog_color), T(1.0) - std::exp(-m.fog_density * t * t));
  T fade = clamp01((t - m.fade_start) * m.fade_scale);
  return mix(col, sky(rd, m), fade * fade * (T(3.0) - T(2.0) * fade));
}

// sdf_sample's ray direction through the image point (fx, fy) (pixels from
// the bottom left, a pixel's centre at + 0.5) of a W x H image.
template <class T>
Vec<T> ray_direction(const MarchValuesOf<T>& m, T fx, T fy, T W, T H) {
  T ux = (T(2.0) * fx - W) / H, uy = (T(2.0) * fy - H) / H;
  return normalize(ux * v3(m.right) + uy * v3(m.up) + v3(m.forward));
}


// The colour maps of the steps view and its legend, in float whatever the
// precision (they map step counts to colours).
using V3 = Vec<float>;

inline V3 heat(float f) {
  f = clamp01(f) * 3.0f;
  const V3 a{0.0f, 0.0f, 0.3f}, b{0.0f, 0.8f, 1.0f}, c{1.0f, 1.0f, 0.0f}, d{1.0f, 0.0f, 0.0f};
  if (f < 1.0f) return mix(a, b, f);
  if (f < 2.0f) return mix(b, c, f - 1.0f);
  return mix(c, d, f - 2.0f);
}

inline bool glyph(int d, int gx, int gy) {
  constexpr int font[10] = {0x7B6F, 0x749A, 0x73E7, 0x79E7, 0x49ED, 0x79CF, 0x7BCF, 0x4927, 0x7BEF, 0x79EF};
  return ((font[d] >> (gy * 3 + gx)) & 1) != 0;
}

inline int digits(int n) { return n >= 10000 ? 5 : n >= 1000 ? 4 : n >= 100 ? 3 : n >= 10 ? 2 : 1; }

inline bool label(int n, int x0, int x, int y, int sc) {
  int cx = x - x0, len = digits(n);
  if (cx < 0 || y < sc || y >= 6 * sc) return false;
  int ci = cx / (4 * sc);
  int gx = (cx - ci * 4 * sc) / sc;
  if (ci >= len || gx >= 3) return false;
  int e = len - 1 - ci;
  int p = e == 0 ? 1 : e == 1 ? 10 : e == 2 ? 100 : e == 3 ? 1000 : 10000;
  return glyph((n / p) % 10, gx, y / sc - 1);
}

inline V3 legend(float fx, float fy, float hs, float W, int max_steps) {
  int sc = static_cast<int>(hs) / 7, x = static_cast<int>(fx), y = static_cast<int>(hs) - 1 - static_cast<int>(fy);
  int w = static_cast<int>(W), n = max_steps;
  int right = w - sc - (digits(n) * 4 - 1) * sc;
  if (sc > 0 && (label(0, sc, x, y, sc) || label(n, right, x, y, sc))) return {0.85f, 0.85f, 0.85f};
  return heat((fx - 0.5f) / gmax(W - 1.0f, 1.0f));
}

// A colour channel in [0, 1] as the RGBA8 image's byte.
template <class T>
uint8_t unorm8(T v) { return static_cast<uint8_t>(clamp01(v) * T(255.0) + T(0.5)); }

template <class T>
T exact_grey(T v) { return v >= T(1) ? T(1) : gmin(v, T(254) / T(255)); }

}  // namespace sdf::render::steps
