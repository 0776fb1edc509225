// ---- main: probe ----
uniform sampler2D uPoints;
// The probe: map() at the points of a float texture, one point per texel,
// written to a float target (with SDF_GRADIENT, also the central-difference
// gradient with step SDF_EPS), so tests read the shader's own numbers.
void main() {
  vec3 q = texelFetch(uPoints, ivec2(gl_FragCoord.xy), 0).xyz;
#ifdef SDF_GRADIENT
  const vec2 e = vec2(SDF_EPS, 0.0);
  vec3 g = vec3(map(q + e.xyy) - map(q - e.xyy), map(q + e.yxy) - map(q - e.yxy), map(q + e.yyx) - map(q - e.yyx));
  fragColor = vec4(map(q), g / (2.0 * SDF_EPS));
#else
  fragColor = vec4(map(q), 0.0, 0.0, 0.0);
#endif
}
