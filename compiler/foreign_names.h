// Names from other signed-distance vocabularies and what sdfc calls them.
//
// Read by the checker when a name or a function is unknown: iq's articles
// (sdTorus, opSmoothUnion), hg_sdf (fBox, pMod3) and Shadertoy's inputs
// (iTime, fragCoord). A row maps a foreign name to an sdfc built-in or input
// with a note on how the call differs, or (sdfc null) to nothing, with the
// note saying why the field cannot have it. A row's rewrite says how the
// call reads in sdfc, its arguments by position: "$2" is the second
// argument's text, "$2.y" its y (the literal's own component where it is
// written vec2(...) or vec3(...)); a position the rewrite leaves out must be
// the point p, and the call must have as many arguments as the highest
// position named. The checker offers the rewritten call as the fix-it only
// where the call fits (Checker::foreign_rewrite) and otherwise says in the
// help what to write; a row without a rewrite (its arguments do not map one
// to one, as opRep's moved point) has no fix-it. Every row's rewrite is
// applied and checked by tests/unit/fixit_test.cpp. find_foreign() only returns a row
// whose target exists in this build (find_builtin or an input), so a row for
// a primitive that is not built in reads as an unknown name, never as advice
// to call something missing.
#pragma once
#include <string_view>

#include "builtins.h"

namespace sdf {

struct ForeignName {
  const char* name;    // as written elsewhere: "sdTorus"
  const char* source;  // whose name it is: "iq's", "hg_sdf's", "Shadertoy's"
  const char* sdfc;    // sdfc's built-in or input, or nullptr: not available in a field
  const char* rewrite; // the call as sdfc writes it ("torus($2.x, $2.y)"), or nullptr: no fix-it
  const char* note;    // how sdfc's call differs, or why it is not available
};

// sdfc's shapes read the point p themselves and combinations take shapes,
// where iq's and hg_sdf's functions take p (or a distance) first.
inline constexpr const char* kNoP = "sdfc's shapes read the point p themselves: drop the p argument";
inline constexpr const char* kNoField =
    "a field is a function of the point p only (and of t and the params): the pixel, the screen and "
    "the output colour belong to the renderer";

inline constexpr ForeignName kForeignNames[] = {
    // iq's primitives (iquilezles.org, "distance functions")
    {"sdSphere", "iq's", "sphere", "sphere($2)", "sdSphere(p, r) is sphere(r); sdfc's shapes read p themselves"},
    {"sdBox", "iq's", "box", "box($2)", "sdBox(p, b) is box(b), b the half-extents; sdfc's shapes read p themselves"},
    {"sdRoundBox", "iq's", "round_box", "round_box($2, $3)", "sdRoundBox(p, b, r) is round_box(b, r); sdfc's shapes read p themselves"},
    {"sdTorus", "iq's", "torus", "torus($2.x, $2.y)", "sdTorus(p, vec2(R, r)) is torus(R, r); sdfc's shapes read p themselves"},
    {"sdCapsule", "iq's", "capsule", "capsule($2, $3, $4)", "sdCapsule(p, a, b, r) is capsule(a, b, r); sdfc's shapes read p themselves"},
    {"sdCylinder", "iq's", "cylinder", "translate(cylinder($2.z), vec3($2.x, 0, $2.y))", "cylinder(r) is infinite along y; move it with translate"},
    {"sdCappedCylinder", "iq's", "capped_cylinder", "capped_cylinder($3, $2)", "sdCappedCylinder(p, h, r) is capped_cylinder(r, h): radius first"},
    {"sdCone", "iq's", "cone", nullptr, "cone(r, h) takes the base radius and the height, not the angle's sine and cosine"},
    {"sdPlane", "iq's", "plane", "plane($2, $3)", "sdPlane(p, n, h) is plane(n, h); sdfc's shapes read p themselves"},
    {"sdEllipsoid", "iq's", "ellipsoid", "ellipsoid($2)", "sdEllipsoid(p, r) is ellipsoid(r); sdfc's shapes read p themselves"},
    {"sdSegment", "iq's", "segment", "segment($2, $3)", "sdSegment(p, a, b) is segment(a, b); sdfc's shapes read p themselves"},
    {"sdHexPrism", "iq's", "hex_prism", "hex_prism($2)", kNoP},
    {"sdTriPrism", "iq's", "tri_prism", "tri_prism($2)", kNoP},
    {"sdCappedCone", "iq's", "capped_cone", "capped_cone($2, $3, $4)", kNoP},
    {"sdSolidAngle", "iq's", "solid_angle", nullptr, kNoP},
    {"sdLink", "iq's", "link", "link($2, $3, $4)", kNoP},
    {"sdOctahedron", "iq's", "octahedron", "octahedron($2)", kNoP},
    {"sdPyramid", "iq's", "pyramid", "pyramid($2)", kNoP},
    {"sdCircle", "iq's", "circle", "circle($2)", "a 2D profile: extrude or revolve it to make a shape"},
    {"sdPolygon", "iq's", "polygon", nullptr, "a 2D profile: extrude or revolve it to make a shape"},
    {"opExtrusion", "iq's", "extrude", "extrude($2, $3)", "opExtrusion(p, sdf, h) is extrude(profile, h)"},
    {"opRevolution", "iq's", "revolve", "revolve($2, $3)", "opRevolution(p, sdf, o) is revolve(profile, o)"},
    // iq's operators
    {"opU", "iq's", "union", "union($1, $2)", "union takes any number of shapes"},
    {"opUnion", "iq's", "union", "union($1, $2)", "union takes any number of shapes"},
    {"opS", "iq's", "subtract", "subtract($2, $1)", "iq's opS(d1, d2) removes d1 from d2: subtract(d2, d1)"},
    {"opSubtraction", "iq's", "subtract", "subtract($2, $1)", "iq's opSubtraction(d1, d2) removes d1 from d2: subtract(d2, d1)"},
    {"opI", "iq's", "intersect", "intersect($1, $2)", "intersect takes any number of shapes"},
    {"opIntersection", "iq's", "intersect", "intersect($1, $2)", "intersect takes any number of shapes"},
    {"opSmoothUnion", "iq's", "smooth_union", "smooth_union($1, $2, k: $3)", "opSmoothUnion(d1, d2, k) is smooth_union(d1, d2, k: k): k by name"},
    {"opSmoothSubtraction", "iq's", "smooth_subtract", "smooth_subtract($2, $1, k: $3)",
     "iq's opSmoothSubtraction(d1, d2, k) removes d1 from d2: smooth_subtract(d2, d1, k: k)"},
    {"opSmoothIntersection", "iq's", "smooth_intersect", "smooth_intersect($1, $2, k: $3)",
     "opSmoothIntersection(d1, d2, k) is smooth_intersect(d1, d2, k: k): k by name"},
    {"opRep", "iq's", "repeat", nullptr, "opRep(p, c) moves the point; repeat(shape, c) takes the shape"},
    {"opRepetition", "iq's", "repeat", nullptr, "opRepetition(p, s) moves the point; repeat(shape, s) takes the shape"},
    {"opRepLim", "iq's", "repeat", nullptr, "repeat(shape, period, count: n) limits the copies"},
    {"opTwist", "iq's", "twist", nullptr, "opTwist(p, k) moves the point; twist(shape, k) takes the shape"},
    {"opCheapBend", "iq's", "bend", nullptr, "opCheapBend(p, k) moves the point; bend(shape, k) takes the shape"},
    {"opRound", "iq's", "rounded", "rounded($1, $2)", "opRound(d, r) is rounded(shape, r)"},
    {"opOnion", "iq's", "shell", "shell($1, $2)", "opOnion(d, t) is shell(shape, t)"},
    {"opElongate", "iq's", "elongate", nullptr, "elongate takes the shape and the elongation"},
    // hg_sdf (mercury.sexy/hg_sdf)
    {"fSphere", "hg_sdf's", "sphere", "sphere($2)", "fSphere(p, r) is sphere(r); sdfc's shapes read p themselves"},
    {"fBox", "hg_sdf's", "box", "box($2)", "fBox(p, b) is box(b); sdfc's shapes read p themselves"},
    {"fBoxCheap", "hg_sdf's", "box", "box($2)", "box is the exact distance"},
    {"fTorus", "hg_sdf's", "torus", "torus($3, $2)", "fTorus(p, small, large) is torus(large, small): the large radius first"},
    {"fCapsule", "hg_sdf's", "capsule", "capsule($2, $3, $4)", "capsule(a, b, r) takes the segment's ends"},
    {"fCylinder", "hg_sdf's", "capped_cylinder", "capped_cylinder($2, $3)", "fCylinder(p, r, height) is capped_cylinder(r, height)"},
    {"fPlane", "hg_sdf's", "plane", "plane($2, $3)", "fPlane(p, n, distanceFromOrigin) is plane(n, distanceFromOrigin)"},
    {"fOctahedron", "hg_sdf's", "octahedron", "octahedron($2)", kNoP},
    {"fHexagonCircumcircle", "hg_sdf's", "hex_prism", nullptr, kNoP},
    {"fOpUnionRound", "hg_sdf's", "smooth_union", "smooth_union($1, $2, k: $3)", "the nearest is smooth_union(a, b, k: r), a polynomial blend"},
    {"fOpIntersectionRound", "hg_sdf's", "smooth_intersect", "smooth_intersect($1, $2, k: $3)", "the nearest is smooth_intersect(a, b, k: r)"},
    {"fOpDifferenceRound", "hg_sdf's", "smooth_subtract", "smooth_subtract($1, $2, k: $3)", "the nearest is smooth_subtract(a, b, k: r)"},
    {"pMod1", "hg_sdf's", "repeat", nullptr, "pMod1(p.x, size) moves the point; repeat(shape, vec3(size, 0, 0)) takes the shape"},
    {"pMod2", "hg_sdf's", "repeat", nullptr, "pMod2(p.xz, size) moves the point; repeat(shape, vec3(x, 0, z)) takes the shape"},
    {"pMod3", "hg_sdf's", "repeat", nullptr, "pMod3(p, size) moves the point; repeat(shape, size) takes the shape"},
    {"pModPolar", "hg_sdf's", "polar", nullptr, "pModPolar(p.xz, n) moves the point; polar(shape, n) takes the shape"},
    // OpenSCAD's and Curv's cube: the side, where box takes the half-extents
    {"cube", "OpenSCAD's and Curv's", "box", "box(vec3($1) / 2)",
     "cube(s) has side s; box takes the half-extents: box(vec3(s / 2)) is centred at the origin"},
    // Shadertoy's inputs
    {"iTime", "Shadertoy's", "t", "t", "sdfc's time, in seconds"},
    {"iGlobalTime", "Shadertoy's", "t", "t", "sdfc's time, in seconds"},
    {"iResolution", "Shadertoy's", nullptr, nullptr, kNoField},
    {"fragCoord", "Shadertoy's", nullptr, nullptr, kNoField},
    {"gl_FragCoord", "GLSL's", nullptr, nullptr, kNoField},
    {"fragColor", "Shadertoy's", nullptr, nullptr, kNoField},
    {"iFrame", "Shadertoy's", nullptr, nullptr, "a field is a function of the point p only: use t for time"},
    {"iMouse", "Shadertoy's", nullptr, nullptr, "a field is a function of the point p only: use a param for a value to tune"},
    {"iChannel0", "Shadertoy's", nullptr, nullptr, "a field is a function of the point p only: there are no textures; noise(p) and fbm(p) give detail"},
};

// The names a scene can always read (the checker's inputs).
inline bool is_scene_input(std::string_view name) { return name == "p" || name == "t" || name == "PI" || name == "TAU"; }

// The row for a foreign name whose target this build has, or nullptr.
inline const ForeignName* find_foreign(std::string_view name) {
  for (const ForeignName& f : kForeignNames) {
    if (name != f.name) continue;
    if (!f.sdfc || is_scene_input(f.sdfc) || find_builtin(f.sdfc)) return &f;
    return nullptr;
  }
  return nullptr;
}

}  // namespace sdf
