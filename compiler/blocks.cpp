#include "blocks.h"

#include "source.h"

namespace sdf {
namespace {

constexpr double kInf = 1e300;
const EntryRange kNonNeg{.lo = 0};
const EntryRange kPositive{.lo = 0, .lo_open = true};
const EntryRange kFlag{.lo = 0, .hi = 1};
const EntryRange kUnit{.lo = 0, .hi = 1};
EntryRange ints(double lo, double hi) { return {.lo = lo, .hi = hi}; }

using B = BlockKind;
using T = EntryType;

// The defaults are render/settings.h's (blocks_test checks them).
std::vector<EntryDecl> make_entries() {
  return {
      {.block = B::Camera, .name = "eye", .type = T::Vec3, .def = {3.0, 2.2, 4.0}, .doc = "where the camera is"},
      {.block = B::Camera, .name = "target", .type = T::Vec3, .def = {0, 0, 0}, .doc = "the point it looks at"},
      {.block = B::Camera, .name = "up", .type = T::Vec3, .def = {0, 1, 0}, .doc = "the direction that is up in the image"},
      {.block = B::Camera, .name = "fov", .type = T::Float, .range = {.lo = 0, .hi = 180, .lo_open = true, .hi_open = true},
       .def = {58.10920819815429}, .doc = "vertical field of view, degrees (the default is a focal length of 1.8)"},

      {.block = B::Light, .name = "direction", .type = T::Vec3, .def = {0.6, 0.8, 0.4},
       .doc = "a directional light: the direction towards the light (not with position)"},
      {.block = B::Light, .name = "position", .type = T::Vec3, .def = {0, 5, 0},
       .doc = "a point light: where it is (not with direction)"},
      {.block = B::Light, .name = "color", .type = T::Vec3, .def = {1.0, 0.95, 0.85}, .doc = "the light's colour"},
      {.block = B::Light, .name = "intensity", .type = T::Float, .range = kNonNeg, .def = {1}, .doc = "a factor on the colour"},
      {.block = B::Light, .name = "softness", .type = T::Float, .range = kPositive, .def = {8},
       .doc = "iq's penumbra factor k: larger is harder"},
      {.block = B::Light, .name = "shadows", .type = T::Flag, .range = kFlag, .def = {1}, .doc = "whether it casts shadows"},

      {.block = B::Material, .name = "color", .type = T::Vec3, .reads_p = true, .def = {0.85, 0.75, 0.60},
       .doc = "albedo"},
      {.block = B::Material, .name = "specular", .type = T::Float, .reads_p = true, .range = kNonNeg, .def = {0.25},
       .doc = "strength of the highlight"},
      {.block = B::Material, .name = "roughness", .type = T::Float, .reads_p = true, .range = kUnit, .def = {0.5},
       .doc = "0 is a sharp highlight, 1 a broad one"},
      {.block = B::Material, .name = "bump", .type = T::Float, .reads_p = true, .def = {0},
       .doc = "a height field whose gradient is added to the shading normal (the geometry stays)"},

      {.block = B::Background, .name = "sky", .type = T::Vec3, .def = {0.35, 0.50, 0.80}, .doc = "the sky straight up"},
      {.block = B::Background, .name = "horizon", .type = T::Vec3, .def = {0.80, 0.87, 1.0},
       .doc = "the sky towards the horizon and below"},
      {.block = B::Background, .name = "fog_color", .type = T::Vec3, .def = {0.80, 0.87, 1.0}, .doc = "the fog's colour"},
      {.block = B::Background, .name = "fog_density", .type = T::Float, .range = kNonNeg, .def = {0.002},
       .doc = "fog = 1 - exp(-density * t^2) at ray length t"},

      // The render block: every knob of render/knobs.h, in its order
      // (knobs_test checks both agree); the presets change only some of them.
      {.block = B::Render, .name = "steps", .type = T::Int, .constant = true, .range = ints(1, 4096), .def = {192},
       .doc = "the march's step budget per ray"},
      {.block = B::Render, .name = "hit", .type = T::Float, .constant = true, .range = {.lo = 0, .hi = 1, .lo_open = true},
       .def = {4e-4}, .doc = "hit when d < hit * max(t, hit_floor)"},
      {.block = B::Render, .name = "hit_floor", .type = T::Float, .constant = true, .range = kNonNeg, .def = {0.1},
       .doc = "the ray length below which the hit threshold stops shrinking"},
      {.block = B::Render, .name = "relax", .type = T::Float, .constant = true, .range = {.lo = 1, .hi = 2}, .def = {1.9},
       .doc = "over-relaxation factor (1: plain sphere tracing; render.march says how steps use it; a step that "
              "overshoots falls back)"},
      {.block = B::Render, .name = "march", .type = T::Int, .constant = true, .range = {.choices = {0, 1}, .n_choices = 2},
       .def = {1},
       .doc = "0: relaxed, every step relax * d (Keinert et al.); 1: accelerated, each step d * (1 + (relax - 1) * q), "
              "q in [0, 2] from the last two distances (Balint and Valasek)"},
      {.block = B::Render, .name = "min_step", .type = T::Float, .constant = true, .range = kNonNeg, .def = {0},
       .doc = "the smallest step taken"},
      {.block = B::Render, .name = "far", .type = T::Float, .constant = true, .range = kPositive, .def = {40},
       .doc = "the ray length at which a ray is sky"},
      {.block = B::Render, .name = "step_scale", .type = T::Float, .constant = true,
       .range = {.lo = 0, .hi = 2, .lo_open = true}, .def = {1},
       .doc = "every step is d * step_scale (below 1 safer, above 1 faster and may overshoot)"},
      {.block = B::Render, .name = "lipschitz", .type = T::Float, .constant = true,
       .range = {.lo = 1, .hi = 1000, .or_zero = true}, .def = {0},
       .doc = "0: the compiler's derived bounds per part; L: one global bound, every step d / L"},
      {.block = B::Render, .name = "normal_eps", .type = T::Float, .constant = true,
       .range = {.lo = 0, .hi = 1, .lo_open = true}, .def = {5e-4}, .doc = "the normal's step, scaled by max(t, 1)"},
      {.block = B::Render, .name = "normal_taps", .type = T::Int, .constant = true, .range = {.choices = {4, 6}, .n_choices = 2},
       .def = {6}, .doc = "6: central differences; 4: the tetrahedron"},
      {.block = B::Render, .name = "ao", .type = T::Flag, .constant = true, .range = kFlag, .def = {1},
       .doc = "ambient occlusion on (1) or off (0)"},
      {.block = B::Render, .name = "ao_samples", .type = T::Int, .constant = true, .range = ints(1, 16), .def = {5},
       .doc = "samples along the normal"},
      {.block = B::Render, .name = "ao_delta", .type = T::Float, .constant = true, .range = kPositive, .def = {0.1},
       .doc = "sample i at i * ao_delta, weight 1 / 2^i"},
      {.block = B::Render, .name = "ao_strength", .type = T::Float, .constant = true, .range = kNonNeg, .def = {3},
       .doc = "ao = clamp(1 - ao_strength * occlusion, 0, 1)"},
      {.block = B::Render, .name = "shadows", .type = T::Flag, .constant = true, .range = kFlag, .def = {1},
       .doc = "soft shadows on (1) or off (0)"},
      {.block = B::Render, .name = "shadow_steps", .type = T::Int, .constant = true, .range = ints(1, 256), .def = {32},
       .doc = "the shadow march's step budget per light"},
      {.block = B::Render, .name = "shadow_softness", .type = T::Float, .constant = true, .range = kNonNeg, .def = {0},
       .doc = "every light's penumbra factor k (larger is harder); 0 keeps each light's own softness"},
      {.block = B::Render, .name = "shadow_start", .type = T::Float, .constant = true, .range = kNonNeg, .def = {0.02},
       .doc = "the shadow ray starts this far from the hit"},
      {.block = B::Render, .name = "shadow_min_step", .type = T::Float, .constant = true, .range = kPositive, .def = {0.02},
       .doc = "each shadow step is clamp(d, shadow_min_step, shadow_max_step)"},
      {.block = B::Render, .name = "shadow_max_step", .type = T::Float, .constant = true, .range = kPositive, .def = {0.5},
       .doc = "the longest shadow step"},
      {.block = B::Render, .name = "octaves", .type = T::Int, .constant = true, .range = ints(1, 16), .def = {16},
       .doc = "no fbm sums more octaves than this"},
      {.block = B::Render, .name = "lod", .type = T::Flag, .constant = true, .range = kFlag, .def = {1},
       .doc = "fbm drops octaves finer than a pixel where it is evaluated (1) or sums them all (0)"},
      {.block = B::Render, .name = "aa", .type = T::Int, .constant = true, .range = ints(1, 8), .def = {1},
       .doc = "aa x aa samples per pixel"},
      {.block = B::Render, .name = "specular", .type = T::Flag, .constant = true, .range = kFlag, .def = {1},
       .doc = "highlights on (1) or off (0)"},
      {.block = B::Render, .name = "fog", .type = T::Flag, .constant = true, .range = kFlag, .def = {1},
       .doc = "fog on (1) or off (0)"},
      {.block = B::Render, .name = "bump", .type = T::Flag, .constant = true, .range = kFlag, .def = {1},
       .doc = "materials' bump on (1) or off (0)"},
      {.block = B::Render, .name = "gamma", .type = T::Float, .constant = true, .range = {.lo = 0.1, .hi = 10}, .def = {2.2},
       .doc = "output gamma"},
  };
}

}  // namespace

bool EntryRange::contains(double x) const {
  if (or_zero && x == 0) return true;
  if (n_choices > 0) {
    for (size_t i = 0; i < n_choices; ++i)
      if (x == choices[i]) return true;
    return false;
  }
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  return hi_open ? x < hi : x <= hi;
}

std::string EntryRange::text() const {
  if (or_zero) {
    EntryRange rest = *this;
    rest.or_zero = false;
    return "0 or " + rest.text();
  }
  if (n_choices > 0) {
    std::string s;
    for (size_t i = 0; i < n_choices; ++i) s += (i == 0 ? "" : i + 1 == n_choices ? " or " : ", ") + number_text(choices[i]);
    return s;
  }
  bool has_lo = lo > -kInf, has_hi = hi < kInf;
  if (has_lo && has_hi)
    return "in " + std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : ">= ") + number_text(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + number_text(hi);
  return "";
}

const std::vector<EntryDecl>& block_entries() {
  static const std::vector<EntryDecl> table = make_entries();
  return table;
}

const EntryDecl* find_entry(BlockKind block, std::string_view name) {
  for (const EntryDecl& e : block_entries())
    if (e.block == block && name == e.name) return &e;
  return nullptr;
}

std::vector<std::string_view> entry_names(BlockKind block) {
  std::vector<std::string_view> out;
  for (const EntryDecl& e : block_entries())
    if (e.block == block) out.push_back(e.name);
  return out;
}

const char* block_name(BlockKind block) {
  switch (block) {
    case BlockKind::Camera: return "camera";
    case BlockKind::Light: return "light";
    case BlockKind::Material: return "material";
    case BlockKind::Background: return "background";
    case BlockKind::Render: return "render";
  }
  return "?";
}

bool block_kind(std::string_view keyword, BlockKind& out) {
  for (BlockKind b : {BlockKind::Camera, BlockKind::Light, BlockKind::Material, BlockKind::Background, BlockKind::Render})
    if (keyword == block_name(b)) {
      out = b;
      return true;
    }
  return false;
}

const char* entry_type_name(EntryType t) {
  switch (t) {
    case EntryType::Float: return "float";
    case EntryType::Vec3: return "vec3";
    case EntryType::Int: return "int";
    case EntryType::Flag: return "0 or 1";
  }
  return "?";
}

std::string describe(const EntryDecl& e) {
  std::string s = std::string(e.name) + ": " + entry_type_name(e.type);
  std::string range = e.type == EntryType::Flag ? "" : e.range.text();
  if (!range.empty()) s += " " + range;
  s += " = ";
  if (e.def.size() == 1) {
    s += number_text(e.def[0]);
  } else {
    s += "vec3(";
    for (size_t k = 0; k < e.def.size(); ++k) s += (k ? ", " : "") + number_text(e.def[k]);
    s += ")";
  }
  if (e.constant) s += " (constant)";
  if (e.reads_p) s += " (may read p)";
  return s + " -- " + e.doc;
}

std::string describe_blocks() {
  std::string out;
  for (BlockKind b : {BlockKind::Camera, BlockKind::Light, BlockKind::Material, BlockKind::Background, BlockKind::Render}) {
    out += std::string(block_name(b)) + (b == BlockKind::Light ? " [LABEL]" : b == BlockKind::Material ? " NAME" : "") + " {\n";
    for (const EntryDecl& e : block_entries())
      if (e.block == b) out += "  " + describe(e) + "\n";
    out += "}\n";
  }
  return out;
}

}  // namespace sdf
