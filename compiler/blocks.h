// Settings blocks: the one table of their entries.
//
// A scene may hold a camera block, up to kMaxLights light blocks, material
// blocks (one per name), a background block and a render block. This table
// declares every entry each block may have: its type, whether it may read
// the point p, whether it must be a compile-time constant, its range and its
// default. The checker reads it to check entries and to name the roots it
// makes of them, the diagnostics read it for "did you mean", and the docs
// list it (describe()). The defaults are the renderer's
// (render/settings.h); tests/unit/blocks_test.cpp checks they agree.
//
// Every entry given in a camera, light, background or render block becomes a
// per-frame root of the scene named BLOCK.ENTRY ("camera.eye",
// "render.steps"), lights numbered in file order ("light.0.direction").
// Material entries are fields evaluated where a painted shape is evaluated;
// they reach the scene through the roots material.color, material.specular,
// material.roughness and material.bump (see checker.h).
#pragma once
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace sdf {

enum class BlockKind : uint8_t { Camera, Light, Material, Background, Render };

enum class EntryType : uint8_t {
  Float,
  Vec3,  // a float is broadcast
  Int,   // a float holding a whole number
  Flag,  // 0 or 1
};

// The values an entry allows: an interval whose ends may be open or
// unbounded, or (when n_choices > 0) one of a few numbers.
struct EntryRange {
  double lo = -1e300, hi = 1e300;
  bool lo_open = false, hi_open = false;
  std::array<double, 4> choices = {};  // the first n_choices
  size_t n_choices = 0;
  bool or_zero = false;  // 0 is allowed too (a knob whose 0 means "derived" or "the lights' own")
  bool contains(double x) const;
  std::string text() const;  // "in (0, 180)", ">= 0", "4 or 6", "0 or in [1, 1000]", "" when unbounded
};

struct EntryDecl {
  BlockKind block;
  const char* name;
  EntryType type;
  bool reads_p = false;   // may read the point (materials only)
  bool constant = false;  // must be known at compile time (render: they size loops)
  EntryRange range = {};
  std::vector<double> def = {};  // one value per component
  const char* doc = "";
};

inline constexpr int kMaxLights = 4;

// The default look of a scene's unpainted parts: the members of its
// top-level union (a union or smooth_union that is the scene, seen through
// the top-level lets it names and instancing calls such as translate). A member that spans the horizon (a plane,
// a terrain, a repetition along x and z: checker_blocks.cpp) is the ground
// and gets kGroundMaterial; the others get kPalette in turn, the first the
// material block's defaults (so a scene of one shape looks as before). A
// union of more than kPaletteMembers members (a loop of copies) keeps the
// default material: a colour per member would make the material roots as
// long as the union, and undo what instancing saves. Each row is colour,
// specular, roughness and bump (Materials' order).
inline constexpr size_t kPaletteMembers = 16;
using PaletteMaterial = std::array<double, 6>;
inline constexpr PaletteMaterial kGroundMaterial = {0.46, 0.46, 0.47, 0.1, 0.8, 0};
inline constexpr std::array<PaletteMaterial, 6> kPalette = {{
    {0.85, 0.75, 0.60, 0.25, 0.5, 0},  // sand: the material block's defaults
    {0.34, 0.52, 0.78, 0.25, 0.5, 0},  // slate blue
    {0.80, 0.40, 0.32, 0.25, 0.5, 0},  // terracotta
    {0.45, 0.66, 0.42, 0.25, 0.5, 0},  // sage
    {0.86, 0.68, 0.30, 0.25, 0.5, 0},  // ochre
    {0.60, 0.48, 0.76, 0.25, 0.5, 0},  // lavender
}};

const std::vector<EntryDecl>& block_entries();
const EntryDecl* find_entry(BlockKind block, std::string_view name);
std::vector<std::string_view> entry_names(BlockKind block);
const char* block_name(BlockKind block);  // "camera", ...
bool block_kind(std::string_view keyword, BlockKind& out);
const char* entry_type_name(EntryType t);  // "float", "vec3", "int", "0 or 1"
// One line for the docs: "fov: float in (0, 180) = 58.1092 -- vertical field of view, degrees".
std::string describe(const EntryDecl& e);
// Every entry of every block, one line each, grouped by block.
std::string describe_blocks();

}  // namespace sdf
