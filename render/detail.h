// Level of detail of fbm: a scene and its render settings -> the scene with
// its fbm octaves capped and faded by their distance from the eye.
//
// Takes a checked Scene (its octaves: scene.h) and the settings of a render's
// first frame; gives detail_scene(), the scene's IR replayed through Ir::make
// (as relative.h replays it) with each octave's term amplitude_i * noise(...)
// rewritten:
//  - an octave i >= settings.detail.max_octaves becomes 0 (the fbm stops at
//    min(octaves, max_octaves); x + 0 folds, so the octave is gone);
//  - with settings.detail.lod, the term is multiplied by
//      w = clamp(2 - 2 s, 0, 1),
//      s = max(f * kFullWavelength / (2 lambda), min(f, kMinSlope * lambda) / a),
//    f = k * |p - eye|, k = 2 tan(fov / 2) / (image height * aa): f is one
//    sample's footprint at p's distance from the eye. lambda is the
//    octave's wavelength in world units: the noise's cell (1) over the
//    largest stretch of the noise's point (its Lipschitz bound over the
//    unit noise's, lipschitz.h, over all space and the params' ranges). a is
//    the octave's amplitude times the constant outer factor of its fbm: the
//    product of the constants that scale the fbm's sum before it meets a
//    non-constant (through negation, products and quotients with constants
//    and sums with constants; the largest where the fbm is used twice), so
//    `0.05 * fbm(q)` and `fbm(q, amplitude: 0.05)` fade alike.
//    So an octave counts fully where its wavelength is kFullWavelength
//    footprints or more, not at all where it is half that or less (detail
//    finer than half a sample only aliases), linearly between; and it fades
//    on its amplitude as well where both its displacement (a against f) and
//    its slope (a / lambda against kMinSlope) are too small to see. The
//    field stays continuous, and w is linear in |p - eye| where it is not
//    0 or 1, so the faded field's Lipschitz bound (what the step bounds
//    derive, after this) stays finite;
//  - an octave whose wavelength is not finite by that bound (a twist's
//    stretch has none over all space) or whose term is not amplitude *
//    noise is only capped, never faded;
//  - an octave that the fade can never reach at this render (a constant
//    amplitude whose w is 0 at nearest_distance(), hence beyond it) becomes
//    0 too: it is not emitted at all.
// The eye is the settings' (a constant, folded by Ir::make) unless the
// scene's camera.eye root reads the time: then the LOD reads that root's
// nodes, which the emitter hoists as per-frame uniforms and the CPU
// renderer computes per frame, and nothing is dropped statically. The fov,
// image height and aa are the first frame's. The same rebuilt scene drives
// both backends, so they agree; `sdfc eval` never sees it (it has no
// camera). A term that Ir::make shares with an identical term outside an
// fbm is faded with it.
#pragma once
#include "host_uniforms.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

// Where a fading octave counts fully: its wavelength in footprints. Chosen
// by measuring (tests/bench/lod_bench.cpp): against a render at aa 4, 2 loses
// 0.5 to 1.3 dB more than 1 near the camera, and 0.5 saves little more.
inline constexpr double kFullWavelength = 1.0;
// The slope (amplitude over wavelength) below which an octave smaller than
// a footprint fades too: a tilt of the normal no 8-bit shading shows.
inline constexpr double kMinSlope = 1.0 / 512;

// One sample's footprint per unit of distance from the eye:
// 2 tan(fov / 2) / (height * aa).
double footprint_per_distance(const RenderSettings& settings, int height);

// How near the eye any surface point of the scene can be: half the field's
// value at the eye (in double, at this frame; the field may over-estimate
// the distance, by twist or displacement, hence the half), 0 inside a solid
// or when the camera.eye root moves with the time.
double nearest_distance(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame);

// The scene with its octaves capped and faded as above, drawn at `height`
// pixels; the scene itself when nothing changes or the replay would pass the
// IR's node limit.
Scene detail_scene(const Scene& scene, const RenderSettings& settings, int height, double nearest);
// The same with nearest_distance() at this frame: what a render draws.
Scene detail_scene(const Scene& scene, const RenderSettings& settings, int height, const FrameInputs& frame);

}  // namespace sdf::render
