// The per-ray steps of march.glsl in C++, for the CPU renderer (cpu.cpp).
//
// Each function here is the GLSL function of the same name (sdf_ dropped),
// with the same float operations in the same order, so that the CPU image
// matches the shader's; the field is evaluated by the caller, in packets,
// and handed in. GLSL's min, max and clamp return the operand that is not
// NaN (llvmpipe), as fminf and fmaxf do.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

#include "shader.h"

namespace sdf::render::steps {

struct V3 {
  float x = 0, y = 0, z = 0;
  float& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline V3 operator*(V3 a, float k) { return {a.x * k, a.y * k, a.z * k}; }
inline V3 operator*(float k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
inline V3 operator/(V3 a, float k) { return {a.x / k, a.y / k, a.z / k}; }
inline V3 v3(const Vec3f& a) { return {a[0], a[1], a[2]}; }

inline float gmin(float a, float b) { return std::fmin(a, b); }
inline float gmax(float a, float b) { return std::fmax(a, b); }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float length(V3 v) { return std::sqrt(dot(v, v)); }
inline V3 normalize(V3 v) { return v / length(v); }
inline float clamp01(float v) { return gmin(gmax(v, 0.0f), 1.0f); }
inline V3 mix(V3 a, V3 b, float f) { return a * (1.0f - f) + b * f; }
inline bool not_finite(float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  return (u & 0x7f800000u) == 0x7f800000u;
}

// The state of sdf_march's loop for one ray.
struct Ray {
  float t = 0, t_prev = 0, d_prev = 0, s_prev = 0, omega = 1;
  int i = 0, steps = 0, cls = 0;
};

// One iteration of sdf_march's loop, d being map(ro + rd * t); false when
// the loop ends (break, or its bound).
inline bool march_step(Ray& r, float d, const MarchValues& m, int max_steps) {
  int i = r.i++;
  r.steps = i + 1;
  if (not_finite(d)) {
    r.cls |= kPixelNonFinite;
    return false;
  }
  if (i == 0 && d < 0.0f) r.cls |= kPixelInside;
  if (r.omega > 1.0f && i > 0 && (d < 0.0f || (std::fabs(r.d_prev) + std::fabs(d)) * m.step_scale < r.s_prev)) {
    r.s_prev = gmax(r.d_prev * m.step_scale, m.min_step);
    r.t = r.t_prev + r.s_prev;
    r.omega = 1.0f;
    return r.i < max_steps;
  }
  float eps = m.hit_eps * gmax(r.t, m.hit_floor);
  if (d < eps) {
    r.cls |= kPixelHit;
    if (i > 0 && d < -eps) r.cls |= kPixelOvershoot;
    return false;
  }
  float s = gmax(d * m.step_scale * r.omega, m.min_step);
  r.t_prev = r.t;
  r.d_prev = d;
  r.s_prev = s;
  r.t = r.t + s;
  if (r.t > m.far) return false;
  return r.i < max_steps;
}

inline void march_finish(Ray& r, const MarchValues& m) {
  if ((r.cls & (kPixelHit | kPixelNonFinite)) == 0 && r.t <= m.far) r.cls |= kPixelOutOfSteps;
}

inline V3 tap(int i, int taps) {
  if (taps == 4)
    return V3{static_cast<float>(((i + 3) >> 1) & 1), static_cast<float>((i >> 1) & 1), static_cast<float>(i & 1)} *
               2.0f -
           V3{1.0f, 1.0f, 1.0f};
  V3 k;
  k[i >> 1] = (i & 1) == 0 ? 1.0f : -1.0f;
  return k;
}

inline float normal_step(V3 p, float t, const MarchValues& m) {
  float a = gmax(gmax(std::fabs(p.x), std::fabs(p.y)), std::fabs(p.z)) + m.origin_scale;
  return gmax(m.normal_eps * gmax(t, 1.0f), a * 4.8e-7f);
}

inline V3 finish_normal(V3 g, V3 rd) {
  float len = length(g);
  return len > 0.0f ? g / len : -rd;
}

// sdf_bump after its loop: g the sum of tap(i) * bump(p + e * tap(i)).
inline V3 bump_normal(V3 g, V3 n, float e) {
  g = g / (2.0f * e);
  V3 b = n - (g - n * dot(g, n));
  return finish_normal(b, -n);
}

inline V3 light_dir(const ShaderLight& l, V3 p, float& tmax, const MarchValues& m) {
  tmax = m.far;
  if (l.info[0] != 1.0f) return v3(l.v);
  V3 dl = v3(l.v) - p;
  tmax = length(dl);
  return dl / tmax;
}

// The material at a hit: the scene's roots or the default.
struct Mat {
  V3 albedo;
  float ks = 0, rough = 0;
};

struct Surface {
  V3 n, ns;
  float ao = 1;
  float sh[kMaxLights] = {1, 1, 1, 1, 1, 1, 1, 1};  // per light
};

// The lighting terms of one hit (for trace_pixel).
struct Terms {
  V3 lin, spe;
  float shadow = 1;
  float dif[kMaxLights] = {};
};

inline V3 shade(V3 p, V3 rd, float t, const Surface& s, const Mat& mat, const MarchValues& m, bool specular,
                bool fog, float& shadow, Terms* terms = nullptr) {
  float r2 = mat.rough * mat.rough;
  float shininess = gmax(2.0f / (r2 * r2) - 2.0f, 1.0f);
  V3 lin, spe;
  shadow = 1.0f;
  for (size_t i = 0; i < m.lights.size(); ++i) {
    const ShaderLight& l = m.lights[i];
    V3 lc = v3(l.color);
    if (l.info[0] == 2.0f) {
      float d = clamp01(0.5f + 0.5f * dot(s.ns, v3(l.v))) * s.ao;
      lin = lin + lc * d;
      if (terms) terms->dif[i] = d;
      continue;
    }
    float tmax;
    V3 ld = light_dir(l, p, tmax, m);
    float dif = clamp01(dot(s.ns, ld));
    float sh = s.sh[i];
    shadow *= sh;
    lin = lin + lc * (dif * sh);
    if (terms) terms->dif[i] = dif;
    if (specular) {
      V3 hv = normalize(ld - rd);
      spe = spe + lc * (dif * sh * mat.ks * std::pow(clamp01(dot(s.ns, hv)), shininess));
    }
  }
  if (terms) terms->lin = lin, terms->spe = spe, terms->shadow = shadow;
  V3 col = mat.albedo * lin + spe;
  if (fog) col = mix(col, v3(m.fog_color), 1.0f - std::exp(-m.fog_density * t * t));
  return col;
}

inline V3 sky(V3 rd, const MarchValues& m) { return mix(v3(m.horizon), v3(m.sky), clamp01(rd.y * 0.5f + 0.5f)); }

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

inline float exact_grey(float v) { return v >= 1.0f ? 1.0f : gmin(v, 254.0f / 255.0f); }

}  // namespace sdf::render::steps
