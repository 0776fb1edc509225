// ---- main: render ----
#define SDF_MAX_STEPS 192
#define SDF_NAN_COLOR vec3(1.0, 0.0, 1.0)
#define SDF_VIEW_SHADED 0
#define SDF_VIEW_STEPS 1
#define SDF_VIEW_NORMALS 2
#define SDF_VIEW_DEPTH 3
#define SDF_VIEW_AO 4
#define SDF_VIEW_SHADOW 5
#define SDF_VIEW_MATERIAL 6
#define SDF_VIEW_STATS 7
#define SDF_VIEW_RAY 8
#define SDF_VIEW 0
#define SDF_MARCH_ACCELERATED 1
#define SDF_AA 1
#define SDF_SAMPLES 1
#define SDF_NORMAL_TAPS 6
#define SDF_AO_SAMPLES 5
#define SDF_SHADOW_STEPS 32
#define SDF_NUM_LIGHTS 2
#define SDF_SECONDARY 43
#define SDF_SPECULAR_ON 1
#define SDF_FOG_ON 1
#define SDF_ALBEDO(p) uMatColor
#define SDF_SPECULAR(p) uMatSpecular
#define SDF_ROUGHNESS(p) uMatRoughness
uniform vec3 uEye;  // camera position
uniform vec3 uCamRight;  // camera basis: right
uniform vec3 uCamUp;  // camera basis: up
uniform vec3 uCamForward;  // camera basis: forward times the focal length 1 / tan(fov / 2)
uniform float uFar;  // ray length at which a ray is sky
uniform float uHitEps;  // hit when d < uHitEps * max(t, uHitFloor)
uniform float uHitFloor;  // the smallest t of the hit threshold
uniform float uMinStep;  // the smallest step
uniform float uRelax;  // over-relaxation factor
uniform float uStepScale;  // every step is d * uStepScale
uniform float uNormalEps;  // central-difference step of the normal at t <= 1
uniform float uOriginScale;  // the largest coordinate of the world position positions are relative to
uniform vec3 uSky;  // sky colour straight up
uniform vec3 uHorizon;  // sky colour at the horizon and below
uniform float uFadeStart;  // hits fade into the sky from this ray length
uniform float uFadeScale;  // sky fade = smoothstep of (t - uFadeStart) * uFadeScale
uniform float uInvGamma;  // 1 / gamma
uniform float uAoDelta;  // AO sample spacing
uniform float uAoStrength;  // AO = clamp(1 - strength * occlusion, 0, 1)
uniform float uShadowStart;  // shadow rays start this far out
uniform float uShadowMinStep;  // shadow steps are clamp(d, min, max)
uniform float uShadowMaxStep;  // shadow steps are clamp(d, min, max)
uniform vec3 uFogColor;  // fog colour
uniform float uFogDensity;  // fog = 1 - exp(-density * t^2)
uniform vec3 uMatColor;  // default material: colour
uniform float uMatSpecular;  // default material: specular
uniform float uMatRoughness;  // default material: roughness
uniform vec3 uLightVec0;  // light: direction towards it, or its position
uniform vec3 uLightColor0;  // light: colour times intensity
uniform vec3 uLightInfo0;  // light: kind (0 directional, 1 point, 2 sky), softness, shadows
uniform vec3 uLightVec1;  // light: direction towards it, or its position
uniform vec3 uLightColor1;  // light: colour times intensity
uniform vec3 uLightInfo1;  // light: kind (0 directional, 1 point, 2 sky), softness, shadows
// The raymarcher: render/settings.h says what it owns. One algorithm,
// implemented twice: here in GLSL and in cpu.cpp over the interpreter, step
// by step with the same float operations in the same order (so the two
// images agree; render_cpu_test.cpp checks it). Settings that bound loops or
// choose code are #defines (shader.cpp); the rest are uniforms.
//
//  1. Camera. uv = (2 * fragCoord - res) / res.y; the host gives the camera's
//     basis (uCamRight, uCamUp, and uCamForward already scaled by the focal
//     length 1 / tan(fov / 2)), so rd = normalize(uv.x * right + uv.y * up +
//     forward). SDF_AA x SDF_AA sub-samples per pixel on a regular grid at
//     offsets (i + 0.5) / aa - 0.5, averaged in linear colour before gamma.
//  2. Stepping (sdf_march). At most SDF_MAX_STEPS evaluations of
//     sdf_field, each one a step: d the distance, v the step value (a lower
//     bound of the distance where d over-estimates, render/step_bounds.h;
//     d itself where it does not). Hit when the distance d < uHitEps *
//     max(t, uHitFloor) (the pixel's footprint); every step is from v: with
//     r = v * uStepScale, a step is max(r * omega, uMinStep),
//     omega starting at uRelax (render.march 0: over-relaxation, Keinert et
//     al. 2014); with SDF_MARCH_ACCELERATED (render.march 1: Balint and
//     Valasek 2018), after the first step it is max(r * (1 + (omega - 1) *
//     q), uMinStep), q = clamp((s - r_prev + r) / (s + r_prev - r), 0, 2)
//     (2 where the denominator is not positive) from the previous step s
//     and step value r_prev: where the surface is a plane, omega 2 and q <= 1
//     give the largest step whose unbounding spheres still overlap. After a
//     step longer than the plain one, when the distance is negative or the
//     unbounding spheres stop overlapping ((|d_prev| + |d|) * uStepScale <
//     the step taken), the ray steps back to the previous point and takes
//     the plain step from there; the relaxed march relaxes no more, the
//     accelerated one keeps the failed point and, when a later point's
//     sphere reaches the failed point's ((d + d_fail) * uStepScale >= t_fail
//     - t, d_fail > 0), moves on to it without evaluating the field again
//     (its distance is known), testing it for a hit. A ray beyond uFar is
//     sky. Classes (the stats
//     view's bits): hit; out of steps; overshoot (a plain step landed at
//     d < -threshold: the field is not a distance bound there; the ray
//     stops as a hit); non-finite distance (NaN or an infinity at a finite
//     point, which no distance bound is: the pixel is SDF_NAN_COLOR, sdfc's
//     NaN rule); inside (d < 0 at the eye).
//  3. Normal. Central differences of map(), 6 taps (or iq's 4-tap
//     tetrahedron, SDF_NORMAL_TAPS 4), with step e = max(uNormalEps *
//     max(t, 1), 4.8e-7 * (max|p| + uOriginScale)): it grows with the
//     distance from the camera and never falls below four ulps of the hit
//     point's largest world coordinate (p is relative to an origin of that
//     size, relative.h), so a scene far from the origin keeps its normals. A zero gradient gives
//     -rd.
//  4. Bump (SDF_BUMP). The tangential part of the central-difference
//     gradient of the scene's field root material.bump, step e, is taken
//     from the normal; the geometry does not change.
//  5. Ambient occlusion (SDF_AO_SAMPLES of them, the seed's 5): occ = sum
//     over i = 1..n of (i * uAoDelta - map(p + n * i * uAoDelta)) / 2^i;
//     ao = clamp(1 - uAoStrength * occ, 0, 1). An open surface has ao = 1.
//  6. Soft shadows (SDF_SHADOW_STEPS per light, only for a light that casts
//     them and faces the point). From p towards the light, t from
//     uShadowStart: res = min(res, softness * h / t) with h the distance,
//     t += clamp(v, uShadowMinStep, uShadowMaxStep) with v the step value
//     (not scaled by uStepScale: a hand-set global bound would need L times
//     the shadow steps, which draft's 16 do not have), until res < 0.001 or t passes the
//     light (uFar for a directional one); shadow = clamp(res, 0, 1).
//     The normal, AO and the penumbra read the distance, never the step.
//     Only the terms switched on are in the shader: AO's code and uniforms
//     with SDF_AO_SAMPLES > 0, the shadows' with SDF_SHADOW_STEPS > 0 (0
//     when no light casts one), the bump's with SDF_BUMP, the specular's
//     (and the material's specular and roughness) with SDF_SPECULAR_ON,
//     the fog's with SDF_FOG_ON.
//     Steps 3, 5 and 6 are one loop with one call of map() (SDF_SECONDARY
//     iterations: the normal's taps, then the AO samples, then each light's
//     shadow march), whose start the driver cannot fold (SDF_ZERO): Mesa
//     inlines every call, so one copy instead of three to five keeps
//     llvmpipe's compile short.
//  7. Shading. Material: the scene's field roots material.color,
//     material.specular, material.roughness at p where the scene has them,
//     else the default material (uniforms). For each light: a directional
//     light from direction L, a point light from its position; diffuse
//     clamp(n.L, 0, 1) * shadow; Blinn-Phong specular ks * diffuse * shadow *
//     clamp(n.h, 0, 1)^(max(2 / roughness^4 - 2, 1)); a sky light (the
//     default fill) is hemispheric, clamp(0.5 + 0.5 n.L, 0, 1) * ao, with no
//     shadow and no specular. colour = albedo * sum(light * diffuse) +
//     sum(light * specular); fog: mix towards uFogColor by 1 - exp(-density *
//     t^2). A miss is the sky: mix(horizon, sky, clamp(0.5 rd.y + 0.5, 0, 1)),
//     and a hit fades into its ray's sky over the last part of far: by
//     f * f * (3 - 2 f), f = clamp((t - uFadeStart) * uFadeScale, 0, 1).
//     Shaded and material views are gamma encoded (pow(c, 1 / gamma)).
//  8. Views (SDF_VIEW): shaded; steps (a heat map of steps / max steps,
//     overshoot in white, a legend strip along the bottom, 1/16 of the
//     height, mapping 0 at the left to SDF_MAX_STEPS at the right and
//     labelled with both numbers where it has room); normals (n * 0.5 + 0.5); depth
//     (1 - t / far, sky black); ao and shadow (grey: exactly 1 is white,
//     anything less at most 254/255; sky black); material (albedo); stats
//     (the first sample's primary ray: R, G the step count's low and high
//     bytes, B its class bits, settings.h; the sample is shaded so that a
//     colour that is not finite sets the non-finite bit); ray (the first
//     sample's primary ray, not shaded: R, G, B the 24-bit fixed point
//     floor(clamp(t / far, 0, 1) * 2^24), at most 2^24 - 1, high byte
//     first; A its class bits; settings.h rays_of decodes it).
//  9. Loop budget: every loop is bounded statically; loop_iterations()
//     (shader.h) gives the worst case per invocation, which llvmpipe cuts
//     off silently at 65,535.
// A NaN or an infinity in a colour also gives SDF_NAN_COLOR; the test is on
// the bits, which no driver may fold away as it may fold isnan().

#define SDF_ZERO min(int(iResolution.z), 0)
#define SDF_HIT 1
#define SDF_OUT_OF_STEPS 2
#define SDF_OVERSHOOT 4
#define SDF_NONFINITE 8
#define SDF_INSIDE 16

bool sdf_not_finite(float v) { return (floatBitsToUint(v) & 0x7f800000u) == 0x7f800000u; }

// Written out so that the CPU renderer can do the same operations in order.
float sdf_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
float sdf_length(vec3 v) { return sqrt(sdf_dot(v, v)); }
vec3 sdf_normalize(vec3 v) { return v / sdf_length(v); }
float sdf_clamp01(float v) { return min(max(v, 0.0), 1.0); }
vec3 sdf_mix(vec3 a, vec3 b, float f) { return a * (1.0 - f) + b * f; }

// The field at p: x the distance, y the step the march advances by (a
// lower bound of the distance that holds where the distance over-estimates:
// render/step_bounds.h). A scene whose distance is its own step has no
// map_march(); both are map() then.
vec2 sdf_field(vec3 p) {
  float d = map(p);
  return vec2(d, d);
}

// Step 2: the primary ray.
struct SdfRay {
  float t;
  int steps;
  int cls;
};

// The step from t after step value r, r_prev a step s_prev before (step 2).
float sdf_step(float r, float r_prev, float s_prev, int i, float omega) {
  float s = r * uStepScale;
  if (i > 0) {
    float rp = r_prev * uStepScale;
    float num = s_prev - rp + s, den = s_prev + rp - s;
    float q = den > 0.0 ? min(max(num / den, 0.0), 2.0) : 2.0;
    return max(s * (1.0 + (omega - 1.0) * q), uMinStep);
  }
  return max(s * omega, uMinStep);
}

SdfRay sdf_march(vec3 ro, vec3 rd) {
  float t = 0.0, t_prev = 0.0, r_prev = 0.0, s_prev = 0.0, omega = uRelax;
  float t_fail = 0.0;
  vec2 f_fail = vec2(-1.0);
  int steps = 0, cls = 0;
  for (int i = 0; i < SDF_MAX_STEPS; i++) {
    vec2 f = sdf_field(ro + rd * t);
    float d = f.x, r = f.y;
    steps = i + 1;
    if (sdf_not_finite(d) || sdf_not_finite(r)) {
      cls |= SDF_NONFINITE;
      break;
    }
    if (i == 0 && d < 0.0) cls |= SDF_INSIDE;
    float plain_prev = max(r_prev * uStepScale, uMinStep);
    if (omega > 1.0 && i > 0 && s_prev > plain_prev && (r < 0.0 || (abs(r_prev) + abs(r)) * uStepScale < s_prev)) {
      t_fail = t;
      f_fail = f;
      s_prev = plain_prev;
      t = t_prev + s_prev;
      continue;
    }
    float eps = uHitEps * max(t, uHitFloor);
    if (d < eps) {
      cls |= SDF_HIT;
      if (i > 0 && d < -eps) cls |= SDF_OVERSHOOT;
      break;
    }
    if (f_fail.y > 0.0 && t < t_fail && (r + f_fail.y) * uStepScale >= t_fail - t) {
      t_prev = t;
      r_prev = r;
      s_prev = t_fail - t;
      t = t_fail;
      d = f_fail.x;
      r = f_fail.y;
      f_fail = vec2(-1.0);
      eps = uHitEps * max(t, uHitFloor);
      if (d < eps) {
        cls |= SDF_HIT;
        break;
      }
    }
    float s = sdf_step(r, r_prev, s_prev, i, omega);
    t_prev = t;
    r_prev = r;
    s_prev = s;
    t = t + s;
    if (t > uFar) break;
  }
  if ((cls & (SDF_HIT | SDF_NONFINITE)) == 0 && t <= uFar) cls |= SDF_OUT_OF_STEPS;
  return SdfRay(t, steps, cls);
}

// Tap i of the normal's central difference: axis i / 2, + then - (6 taps),
// or the tetrahedron's corner i (4 taps).
vec3 sdf_tap(int i) {
  vec3 k = vec3(0.0);
  k[i >> 1] = (i & 1) == 0 ? 1.0 : -1.0;
  return k;
}

float sdf_normal_step(vec3 p, float t) {
  float m = max(max(abs(p.x), abs(p.y)), abs(p.z)) + uOriginScale;
  return max(uNormalEps * max(t, 1.0), m * 4.8e-7);
}

vec3 sdf_finish_normal(vec3 g, vec3 rd) {
  float len = sdf_length(g);
  return len > 0.0 ? g / len : -rd;
}


// Light i: its vector (direction towards it, or its position), its colour
// times intensity, and (kind: 0 directional, 1 point, 2 sky; softness;
// casts shadows).
void sdf_light(int i, out vec3 v, out vec3 c, out vec3 k);

// The direction towards light i from p and how far the light is.
vec3 sdf_light_dir(vec3 lv, vec3 lk, vec3 p, out float tmax) {
  tmax = uFar;
  if (lk.x != 1.0) return lv;
  vec3 dl = lv - p;
  tmax = sdf_length(dl);
  return dl / tmax;
}

// What a hit needs for shading, from the one loop of steps 3, 5 and 6.
struct SdfSurface {
  vec3 n;       // the geometric normal
  vec3 ns;      // the shading normal (bumped)
  float ao;
  float sh[SDF_NUM_LIGHTS];
};

// The next light from `from` on that casts a shadow on p: its index, or
// SDF_NUM_LIGHTS.
int sdf_next_shadow(int from, vec3 p, vec3 ns, out vec3 l, out float tmax, out float k) {
  for (int i = from; i < SDF_NUM_LIGHTS; i++) {
    vec3 lv, lc, lk;
    sdf_light(i, lv, lc, lk);
    if (lk.x == 2.0 || lk.z == 0.0) continue;
    l = sdf_light_dir(lv, lk, p, tmax);
    k = lk.y;
    if (sdf_clamp01(sdf_dot(ns, l)) > 0.0) return i;
  }
  return SDF_NUM_LIGHTS;
}

// Steps 3 to 6 for a hit at p, t along rd.
SdfSurface sdf_surface(vec3 p, vec3 rd, float t) {
  SdfSurface s;
  s.n = vec3(0.0);
  s.ns = vec3(0.0);
  s.ao = 1.0;
  for (int i = 0; i < SDF_NUM_LIGHTS; i++) s.sh[i] = 1.0;
  float e = sdf_normal_step(p, t);
  vec3 g = vec3(0.0);
  float occ = 0.0, w = 0.5, res = 1.0, ts = 0.0, tmax = 0.0, k = 0.0;
  vec3 l = vec3(0.0);
  int phase = 0, j = 0, light = 0;
  for (int i = SDF_ZERO; i < SDF_SECONDARY; i++) {
    vec3 q;
    if (phase == 0) q = p + e * sdf_tap(j);
    else if (phase == 1) q = p + s.n * (float(j + 1) * uAoDelta);
    else if (phase == 2) q = p + l * ts;
    else break;
    vec2 f = sdf_field(q);
    float d = f.x;
    if (phase == 0) {
      g += sdf_tap(j) * d;
      if (++j < SDF_NORMAL_TAPS) continue;
      s.n = sdf_finish_normal(g, rd);
      s.ns = s.n;
      phase = 1;
      j = 0;
      continue;
    }
    else if (phase == 1) {
      float h = float(j + 1) * uAoDelta;
      occ += (h - d) * w;
      w *= 0.5;
      if (++j < SDF_AO_SAMPLES) continue;
      s.ao = sdf_clamp01(1.0 - uAoStrength * occ);
    }
    else {
      res = min(res, k * d / ts);
      ts += min(max(f.y, uShadowMinStep), uShadowMaxStep);
      if (res >= 0.001 && ts <= tmax && ++j < SDF_SHADOW_STEPS) continue;
      s.sh[light] = sdf_clamp01(res);
      light++;
    }
    // The AO is done (or off): the next light's shadow, if any.
    phase = 3;
    light = sdf_next_shadow(light, p, s.ns, l, tmax, k);
    if (light < SDF_NUM_LIGHTS) {
      phase = 2;
      j = 0;
      res = 1.0;
      ts = uShadowStart;
    }
  }
  return s;
}

vec3 sdf_sky(vec3 rd) { return sdf_mix(uHorizon, uSky, sdf_clamp01(rd.y * 0.5 + 0.5)); }

// Step 7: the colour of a hit, and the view's own values beside it.
vec3 sdf_shade(vec3 p, vec3 rd, float t, SdfSurface s, out vec3 albedo, out float shadow) {
  albedo = SDF_ALBEDO(p);
  float ks = SDF_SPECULAR(p);
  float r = SDF_ROUGHNESS(p);
  float r2 = r * r;
  float shininess = max(2.0 / (r2 * r2) - 2.0, 1.0);
  vec3 lin = vec3(0.0), spe = vec3(0.0);
  shadow = 1.0;
  for (int i = SDF_ZERO; i < SDF_NUM_LIGHTS; i++) {
    vec3 lv, lc, lk;
    sdf_light(i, lv, lc, lk);
    if (lk.x == 2.0) {
      lin += lc * (sdf_clamp01(0.5 + 0.5 * sdf_dot(s.ns, lv)) * s.ao);
      continue;
    }
    float tmax;
    vec3 l = sdf_light_dir(lv, lk, p, tmax);
    float dif = sdf_clamp01(sdf_dot(s.ns, l));
    float sh = s.sh[i];
    shadow *= sh;
    lin += lc * (dif * sh);
    vec3 hv = sdf_normalize(l - rd);
    spe += lc * (dif * sh * ks * pow(sdf_clamp01(sdf_dot(s.ns, hv)), shininess));
  }
  vec3 col = albedo * lin + spe;
  col = sdf_mix(col, uFogColor, 1.0 - exp(-uFogDensity * t * t));
  float fade = sdf_clamp01((t - uFadeStart) * uFadeScale);
  return sdf_mix(col, sdf_sky(rd), fade * fade * (3.0 - 2.0 * fade));
}

// The steps view's colours: dark blue, cyan, yellow, red as f goes 0 to 1.
vec3 sdf_heat(float f) {
  f = sdf_clamp01(f) * 3.0;
  if (f < 1.0) return sdf_mix(vec3(0.0, 0.0, 0.3), vec3(0.0, 0.8, 1.0), f);
  if (f < 2.0) return sdf_mix(vec3(0.0, 0.8, 1.0), vec3(1.0, 1.0, 0.0), f - 1.0);
  return sdf_mix(vec3(1.0, 1.0, 0.0), vec3(1.0, 0.0, 0.0), f - 2.0);
}

// The legend's labels: digits of a 3 x 5 pixel font (bit row * 3 + column,
// row 0 at the top), scaled by sc, one column of space between digits.
bool sdf_glyph(int d, int gx, int gy) {
  const int font[10] = int[10](0x7B6F, 0x749A, 0x73E7, 0x79E7, 0x49ED, 0x79CF, 0x7BCF, 0x4927, 0x7BEF, 0x79EF);
  return ((font[d] >> (gy * 3 + gx)) & 1) != 0;
}

int sdf_digits(int n) { return n >= 10000 ? 5 : n >= 1000 ? 4 : n >= 100 ? 3 : n >= 10 ? 2 : 1; }

// Whether pixel (x, y) (y from the strip's top) is ink of the number n
// written from column x0 at scale sc, one row of margin above.
bool sdf_label(int n, int x0, int x, int y, int sc) {
  int cx = x - x0, len = sdf_digits(n);
  if (cx < 0 || y < sc || y >= 6 * sc) return false;
  int ci = cx / (4 * sc);
  int gx = (cx - ci * 4 * sc) / sc;
  if (ci >= len || gx >= 3) return false;
  int e = len - 1 - ci;
  int p = e == 0 ? 1 : e == 1 ? 10 : e == 2 ? 100 : e == 3 ? 1000 : 10000;
  return sdf_glyph((n / p) % 10, gx, y / sc - 1);
}

// The steps view's legend strip along the bottom (hs rows): the heat map
// from 0 steps at the left to SDF_MAX_STEPS at the right, labelled with
// both numbers in light grey when the strip has room (7 rows or more).
vec3 sdf_legend(vec2 fc, float hs) {
  int sc = int(hs) / 7, x = int(fc.x), y = int(hs) - 1 - int(fc.y);
  int w = int(iResolution.x), n = SDF_MAX_STEPS;
  int right = w - sc - (sdf_digits(n) * 4 - 1) * sc;
  if (sc > 0 && (sdf_label(0, sc, x, y, sc) || sdf_label(n, right, x, y, sc))) return vec3(0.85);
  return sdf_heat((fc.x - 0.5) / max(iResolution.x - 1.0, 1.0));
}

// The ao and shadow views: 1 exactly is white, anything less is not.
float sdf_exact_grey(float v) { return v >= 1.0 ? 1.0 : min(v, 254.0 / 255.0); }

// One sample: its colour in the view, linear. bad: a NaN or an infinity.
vec3 sdf_sample(vec2 fc, out SdfRay ray, out bool bad) {
  vec2 uv = (2.0 * fc - iResolution.xy) / iResolution.y;
  vec3 rd = sdf_normalize(uv.x * uCamRight + uv.y * uCamUp + uCamForward);
  ray = sdf_march(uEye, rd);
  bad = (ray.cls & SDF_NONFINITE) != 0;
  bool hit = (ray.cls & SDF_HIT) != 0;
  if (!hit) {
    return sdf_sky(rd);
  }
  vec3 p = uEye + rd * ray.t;
  SdfSurface s = sdf_surface(p, rd, ray.t);
  vec3 albedo;
  float shadow;
  vec3 col = sdf_shade(p, rd, ray.t, s, albedo, shadow);
  bad = bad || sdf_not_finite(col.r) || sdf_not_finite(col.g) || sdf_not_finite(col.b);
  return col;
}

void main() {
  vec3 acc = vec3(0.0);
  bool bad = false;
  SdfRay first;
  for (int i = 0; i < SDF_SAMPLES; i++) {
    vec2 off = (vec2(float(i % SDF_AA), float(i / SDF_AA)) + 0.5) / float(SDF_AA) - 0.5;
    SdfRay ray;
    bool b;
    acc += sdf_sample(gl_FragCoord.xy + off, ray, b);
    bad = bad || b;
    if (i == 0) first = ray;
  }
  vec3 col = acc / float(SDF_SAMPLES);
  col = pow(vec3(sdf_clamp01(col.r), sdf_clamp01(col.g), sdf_clamp01(col.b)), vec3(uInvGamma));
  // No NaN or infinity ever reaches a pixel: it shows as SDF_NAN_COLOR.
  if (bad || sdf_not_finite(col.r) || sdf_not_finite(col.g) || sdf_not_finite(col.b)) col = SDF_NAN_COLOR;
  fragColor = vec4(col, 1.0);
}

void sdf_light(int i, out vec3 v, out vec3 c, out vec3 k) {
  if (i == 0) {
    v = uLightVec0;
    c = uLightColor0;
    k = uLightInfo0;
  }
  else if (i == 1) {
    v = uLightVec1;
    c = uLightColor1;
    k = uLightInfo1;
  }
}
