// ---- main: render ----
#define SDF_MAX_STEPS 192
#define SDF_NAN_COLOR vec3(1.0, 0.0, 1.0)
uniform vec3 uEye;  // camera position
uniform vec3 uTarget;  // camera target
uniform vec3 uUp;  // camera up
uniform float uFocal;  // focal length: 1 / tan(fov / 2)
uniform float uFar;  // ray length at which a ray is sky
uniform float uHitEps;  // hit when d < uHitEps * max(t, 1)
uniform float uNormalEps;  // central-difference step of the normal
// The raymarcher (runtime/render/settings.h says what it owns): sphere
// tracing of map() from the camera of uEye, uTarget, uUp and uFocal, a
// Lambert light and a sky. SDF_MAX_STEPS and SDF_NAN_COLOR are defined by
// the renderer (shader.cpp), the rest are uniforms. Every loop is bounded
// statically: llvmpipe silently stops a shader after 65,535 loop iterations
// in total. A NaN distance anywhere on the ray (sdfc's NaN rule, README)
// marks the pixel SDF_NAN_COLOR, as does a NaN or an infinity in the colour;
// the test is on the bits, which no driver may fold away as it may fold
// isnan().

bool sdf_is_nan(float v) { return (floatBitsToUint(v) & 0x7fffffffu) > 0x7f800000u; }
bool sdf_not_finite(float v) { return (floatBitsToUint(v) & 0x7f800000u) == 0x7f800000u; }

// The six taps of the central difference as one call of map() in a loop
// whose start the driver cannot know (iResolution.z is 1 at run time), so it
// is not unrolled: Mesa inlines every call, and one copy instead of six
// halves llvmpipe's compile. Tap i moves along axis i/2, + then -; the sums
// are exactly the differences map(q + e) - map(q - e).
vec3 sdf_normal(vec3 q) {
  vec3 n = vec3(0.0);
  for (int i = min(int(iResolution.z), 0); i < 6; i++) {
    vec3 e = vec3(0.0);
    e[i >> 1] = (i & 1) == 0 ? 1.0 : -1.0;
    n += e * map(q + uNormalEps * e);
  }
  return normalize(n);
}

void main() {
  vec2 uv = (2.0 * gl_FragCoord.xy - iResolution.xy) / iResolution.y;
  vec3 ro = uEye;
  vec3 ww = normalize(uTarget - ro);
  vec3 uu = normalize(cross(ww, uUp));
  vec3 vv = cross(uu, ww);
  vec3 rd = normalize(uv.x * uu + uv.y * vv + uFocal * ww);
  float dist = 0.0;
  bool hit = false, nan_seen = false;
  for (int i = 0; i < SDF_MAX_STEPS; i++) {
    float h = map(ro + rd * dist);
    if (sdf_is_nan(h)) {
      nan_seen = true;
      break;
    }
    if (h < uHitEps * max(dist, 1.0)) {  // also when the camera starts inside
      hit = true;
      break;
    }
    dist += h;
    if (dist > uFar) break;
  }
  vec3 sky = mix(vec3(0.80, 0.87, 1.0), vec3(0.35, 0.50, 0.80), clamp(rd.y * 0.5 + 0.5, 0.0, 1.0));
  vec3 col = sky;
  if (hit) {
    vec3 n = sdf_normal(ro + rd * dist);
    float dif = clamp(dot(n, normalize(vec3(0.6, 0.8, 0.4))), 0.0, 1.0);
    col = vec3(0.85, 0.75, 0.60) * (0.12 + 0.88 * dif) + 0.15 * sky * (0.5 + 0.5 * n.y);
    col = mix(col, sky, 1.0 - exp(-0.002 * dist * dist));
  }
  // No NaN or infinity ever reaches a pixel: it shows as SDF_NAN_COLOR.
  if (nan_seen || sdf_not_finite(col.r) || sdf_not_finite(col.g) || sdf_not_finite(col.b)) col = SDF_NAN_COLOR;
  fragColor = vec4(pow(col, vec3(0.4545)), 1.0);
}
