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
//      w = clamp(|amplitude_i| / f(p) - 1, 0, 1),  f(p) = k * |p - eye|,
//    k = 2 tan(fov / 2) / (image height * aa): f is one sample's footprint
//    at p's distance from the eye. An octave counts fully where its
//    amplitude is two footprints or more, not at all where it is one or
//    less, and fades linearly between, so the field stays continuous;
//  - an octave that the fade can never reach at this render (a constant
//    amplitude at most k times nearest_distance()) becomes 0 too: it is not
//    emitted at all.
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
