// Camera-relative evaluation: a scene and its render settings -> the same
// scene and settings about another origin, so the renderer works near 0.
//
// Takes a checked Scene and an origin O in double (the eye of the render's
// first frame on a grid, render_origin()) and gives relative_scene(): the scene's IR
// replayed in order through Ir::make with every x, y, z leaf replaced by
// x + O.x, y + O.y, z + O.z. Ir::make's rules then fold the offsets in
// double: a translation's constant meets O's ((x + O.x) - a becomes
// x + (O.x - a)) and a repeat's offset is reduced modulo its period
// (repeat(x + O.x, c) becomes repeat(x + repeat(O.x, c), c)), and, with
// the replay's affine folding on (Ir::set_affine_folding, for every origin
// but 0), a rotation, scale or reflection of x + O.x gathers O's part in one
// constant (c (x + O.x) - s (z + O.z) becomes (c x - s z) + (c O.x - s O.z))
// and a mirror plane that no evaluated point crosses is decided by the point
// range. So a field seen from far away is evaluated in float on small
// coordinates wherever it is an affine map of the point (a rigid motion
// about any far point), or repeats. Roots keep their names and order,
// params their ranges, node_span still names the expression each node came
// from. relative_settings() gives the settings in the same frame: the eye,
// the target and the point lights' positions minus O, subtracted in double
// before the shader's uniforms round them to float. Directions, the far
// plane and every distance along a ray are unchanged, so the image is the
// same wherever the field is representable near the eye.
#pragma once
#include <cmath>

#include "scene.h"
#include "settings.h"

namespace sdf::render {

// The origin of a render: the eye of its first frame's settings (one origin
// for a whole animation, so its shader is built once), each coordinate
// rounded to the nearest multiple of kOriginGrid (exact in double). The
// shader then sees coordinates within kOriginGrid / 2 of the eye, plus the
// scene's own extent near it, and a camera that close to the origin gets the
// plain scene: the same shader as before, no node added.
inline constexpr double kOriginGrid = 64;
Vec3 render_origin(const RenderSettings& first);

// How far from the origin a render with these (world) settings evaluates
// the field, with slack: four times the eye's distance from the origin plus
// twice the far plane plus the farthest point light. A camera that an
// animation moves farther than this from its first frame's origin gets
// float's precision at 1e17 anyway.
double render_reach(const RenderSettings& world, const Vec3& origin);

// The scene with the point read as p + origin, each coordinate ranging over
// [-reach, reach] (Ir::set_point_range: lengths within 2^60 are the plain
// formula). The scene itself when the origin is 0 and reach infinite, or
// when the replay would pass the IR's node limit.
Scene relative_scene(const Scene& scene, const Vec3& origin, double reach = INFINITY);

// The scene over a replay of its IR: ir, where node i of scene.ir became
// id[i]; compacted from the roots, with the roots, params, spans and octaves
// carried over (the first old node that made a new one names its span).
// relative_scene's last step, and detail_scene's (detail.h); bounded_scene's
// (step_bounds.h) with its step field as the new distance.
Scene replayed_scene(const Scene& scene, const Ir& ir, const std::vector<NodeId>& id, NodeId distance = Ir::kNoNode);

// The scene with every noise that reads a point far from its lattice's
// origin spelled out with the corner op (ops.def), so that float keeps the
// point's fraction: a noise operand v = local + w (w the constant that sums
// and scales by constants add, gathered in double) with |w| >= 1024 reads
// local + f, f = w - K, K the whole part of w (a float), and each corner's
// lattice coordinate is K + floor(local + f) (or K - floor(-(local + f)),
// the one above), rounded once, as noise rounds floor(v) in double: the
// same value as noise(v), hashed from the same lattice points, exactly
// while the lattice coordinates are below 2^24; past that both hash the
// lattice point rounded to float. Called on the drawn scene, after its step
// bounds are derived, so the bounds see noise's own gradient rule (the
// corners' trilinear sum bounds far worse in interval arithmetic). The
// scene itself when no noise is that far.
Scene far_noise_scene(const Scene& scene);

// The largest constant the scene's distance adds to an affine map of the
// point (a coordinate, or a combination of them with constant factors)
// before reading it: the magnitude of the positions the field still
// computes with in float (sin(p.x) seen 4e7 away reads x + 4e7), where
// offsets did not fold away, in the point's own units (the constant over
// the map's largest coefficient). A repeat's reduced offset counts as its
// remainder, and what only other roots read (a material's pattern) not at
// all: the normal's taps evaluate the distance alone.
double world_scale(const Scene& scene);

// The settings' positions minus origin (computed in double), with
// world_scale of the relative scene they are drawn with (the normal's step
// stays above the ULP of what the field reads), and a march.lipschitz
// override (>= 1) folded into the step scale.
RenderSettings relative_settings(const RenderSettings& settings, const Vec3& origin, const Scene& relative);

}  // namespace sdf::render
