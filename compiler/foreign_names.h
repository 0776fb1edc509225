// Names from other signed-distance vocabularies and what sdfc calls them.
//
// Read by the checker when a name or a function is unknown: iq's articles
// (sdTorus, opSmoothUnion), hg_sdf (fBox, pMod3) and Shadertoy's inputs
// (iTime, fragCoord). A row maps a foreign name to an sdfc built-in or input
// with a note on how the call differs, or (sdfc null) to nothing, with the
// note saying why the field cannot have it. find_foreign() only returns a row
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
    {"sdSphere", "iq's", "sphere", "sdSphere(p, r) is sphere(r); sdfc's shapes read p themselves"},
    {"sdBox", "iq's", "box", "sdBox(p, b) is box(b), b the half-extents; sdfc's shapes read p themselves"},
    {"sdRoundBox", "iq's", "round_box", "sdRoundBox(p, b, r) is round_box(b, r); sdfc's shapes read p themselves"},
    {"sdTorus", "iq's", "torus", "sdTorus(p, vec2(R, r)) is torus(R, r); sdfc's shapes read p themselves"},
    {"sdCapsule", "iq's", "capsule", "sdCapsule(p, a, b, r) is capsule(a, b, r); sdfc's shapes read p themselves"},
    {"sdCylinder", "iq's", "cylinder", "cylinder(r) is infinite along y; move it with translate"},
    {"sdCappedCylinder", "iq's", "capped_cylinder", "sdCappedCylinder(p, h, r) is capped_cylinder(r, h): radius first"},
    {"sdCone", "iq's", "cone", "cone(r, h) takes the base radius and the height, not the angle's sine and cosine"},
    {"sdPlane", "iq's", "plane", "sdPlane(p, n, h) is plane(n, h); sdfc's shapes read p themselves"},
    {"sdEllipsoid", "iq's", "ellipsoid", "sdEllipsoid(p, r) is ellipsoid(r); sdfc's shapes read p themselves"},
    {"sdSegment", "iq's", "segment", "sdSegment(p, a, b) is segment(a, b); sdfc's shapes read p themselves"},
    {"sdHexPrism", "iq's", "hex_prism", kNoP},
    {"sdTriPrism", "iq's", "tri_prism", kNoP},
    {"sdCappedCone", "iq's", "capped_cone", kNoP},
    {"sdSolidAngle", "iq's", "solid_angle", kNoP},
    {"sdLink", "iq's", "link", kNoP},
    {"sdOctahedron", "iq's", "octahedron", kNoP},
    {"sdPyramid", "iq's", "pyramid", kNoP},
    {"sdCircle", "iq's", "circle", "a 2D profile: extrude or revolve it to make a shape"},
    {"sdPolygon", "iq's", "polygon", "a 2D profile: extrude or revolve it to make a shape"},
    {"opExtrusion", "iq's", "extrude", "opExtrusion(p, sdf, h) is extrude(profile, h)"},
    {"opRevolution", "iq's", "revolve", "opRevolution(p, sdf, o) is revolve(profile, o)"},
    // iq's operators
    {"opU", "iq's", "union", "union takes any number of shapes"},
    {"opUnion", "iq's", "union", "union takes any number of shapes"},
    {"opS", "iq's", "subtract", "iq's opS(d1, d2) removes d1 from d2: subtract(d2, d1)"},
    {"opSubtraction", "iq's", "subtract", "iq's opSubtraction(d1, d2) removes d1 from d2: subtract(d2, d1)"},
    {"opI", "iq's", "intersect", "intersect takes any number of shapes"},
    {"opIntersection", "iq's", "intersect", "intersect takes any number of shapes"},
    {"opSmoothUnion", "iq's", "smooth_union", "opSmoothUnion(d1, d2, k) is smooth_union(d1, d2, k: k): k by name"},
    {"opSmoothSubtraction", "iq's", "smooth_subtract",
     "iq's opSmoothSubtraction(d1, d2, k) removes d1 from d2: smooth_subtract(d2, d1, k: k)"},
    {"opSmoothIntersection", "iq's", "smooth_intersect",
     "opSmoothIntersection(d1, d2, k) is smooth_intersect(d1, d2, k: k): k by name"},
    {"opRep", "iq's", "repeat", "opRep(p, c) moves the point; repeat(shape, c) takes the shape"},
    {"opRepetition", "iq's", "repeat", "opRepetition(p, s) moves the point; repeat(shape, s) takes the shape"},
    {"opRepLim", "iq's", "repeat", "repeat(shape, period, count: n) limits the copies"},
    {"opTwist", "iq's", "twist", "opTwist(p, k) moves the point; twist(shape, k) takes the shape"},
    {"opCheapBend", "iq's", "bend", "opCheapBend(p, k) moves the point; bend(shape, k) takes the shape"},
    {"opRound", "iq's", "rounded", "opRound(d, r) is rounded(shape, r)"},
    {"opOnion", "iq's", "shell", "opOnion(d, t) is shell(shape, t)"},
    {"opElongate", "iq's", "elongate", "elongate takes the shape and the elongation"},
    // hg_sdf (mercury.sexy/hg_sdf)
    {"fSphere", "hg_sdf's", "sphere", "fSphere(p, r) is sphere(r); sdfc's shapes read p themselves"},
    {"fBox", "hg_sdf's", "box", "fBox(p, b) is box(b); sdfc's shapes read p themselves"},
    {"fBoxCheap", "hg_sdf's", "box", "box is the exact distance"},
    {"fTorus", "hg_sdf's", "torus", "fTorus(p, small, large) is torus(large, small): the large radius first"},
    {"fCapsule", "hg_sdf's", "capsule", "capsule(a, b, r) takes the segment's ends"},
    {"fCylinder", "hg_sdf's", "capped_cylinder", "fCylinder(p, r, height) is capped_cylinder(r, height)"},
    {"fPlane", "hg_sdf's", "plane", "fPlane(p, n, distanceFromOrigin) is plane(n, distanceFromOrigin)"},
    {"fOctahedron", "hg_sdf's", "octahedron", kNoP},
    {"fHexagonCircumcircle", "hg_sdf's", "hex_prism", kNoP},
    {"fOpUnionRound", "hg_sdf's", "smooth_union", "the nearest is smooth_union(a, b, k: r), a polynomial blend"},
    {"fOpIntersectionRound", "hg_sdf's", "smooth_intersect", "the nearest is smooth_intersect(a, b, k: r)"},
    {"fOpDifferenceRound", "hg_sdf's", "smooth_subtract", "the nearest is smooth_subtract(a, b, k: r)"},
    {"pMod1", "hg_sdf's", "repeat", "pMod1(p.x, size) moves the point; repeat(shape, vec3(size, 0, 0)) takes the shape"},
    {"pMod2", "hg_sdf's", "repeat", "pMod2(p.xz, size) moves the point; repeat(shape, vec3(x, 0, z)) takes the shape"},
    {"pMod3", "hg_sdf's", "repeat", "pMod3(p, size) moves the point; repeat(shape, size) takes the shape"},
    {"pModPolar", "hg_sdf's", "polar", "pModPolar(p.xz, n) moves the point; polar(shape, n) takes the shape"},
    // Shadertoy's inputs
    {"iTime", "Shadertoy's", "t", "sdfc's time, in seconds"},
    {"iGlobalTime", "Shadertoy's", "t", "sdfc's time, in seconds"},
    {"iResolution", "Shadertoy's", nullptr, kNoField},
    {"fragCoord", "Shadertoy's", nullptr, kNoField},
    {"gl_FragCoord", "GLSL's", nullptr, kNoField},
    {"fragColor", "Shadertoy's", nullptr, kNoField},
    {"iFrame", "Shadertoy's", nullptr, "a field is a function of the point p only: use t for time"},
    {"iMouse", "Shadertoy's", nullptr, "a field is a function of the point p only: use a param for a value to tune"},
    {"iChannel0", "Shadertoy's", nullptr, "a field is a function of the point p only: there are no textures; noise(p) and fbm(p) give detail"},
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
