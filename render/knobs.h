// Knobs: every render setting a user can trade, by name, and the quality
// presets over them.
//
// A knob is one entry of the scene's render block (compiler/blocks.h, the
// checker's table, declares its name, type, range, default and help; this
// file adds where it lives in RenderSettings and what each preset sets it
// to). The same name is settable three ways: `render { steps = 64 }` in the
// scene, `--set render.steps=64` on render and trace, and for aa the
// dedicated `--aa`. The ranges are the table's, checked by the checker for
// the block, by set_knob for the command line and by check_settings for a
// RenderSettings made in code: one source of truth.
//
// Precedence, lowest first:
//   1. the defaults of settings.h;
//   2. a --quality preset other than reference (it replaces the defaults of
//      the knobs it sets);
//   3. the scene's render block (the scene's author knows what it needs:
//      a scene that asks for steps = 400 keeps them under --quality draft);
//   4. --quality reference: the ground truth is tight by definition, so its
//      knobs beat the scene's block (the scene's look knobs, the on/off
//      terms, far, ao_delta, gamma... stay the scene's: no preset sets them);
//   5. --set render.NAME=V and --aa: what the user typed last wins.
//
// The presets set only the knobs that trade time for accuracy (`preset` in
// the row): steps, hit, relax, march, normal_taps, ao_samples,
// shadow_steps, octaves, lod and aa; reference also sets Precision::Double
// (the CPU renderer in double, so it requires the cpu backend). Their
// values, and why:
//   draft:     half the steps (96), a hit threshold 4x looser (1.6e-3),
//              the 4-tap tetrahedron normal, 3 AO samples, 16 shadow
//              steps, 6 fbm octaves: roughly half the field evaluations of
//              default for a preview that still shows the shapes; the
//              march as default's.
//   default:   the defaults of settings.h exactly (a render that does not
//              ask for a preset is the default preset). Its march is the
//              accelerated one at relax 1.9, chosen by steps_bench's table
//              (b): at equal error to plain sphere tracing on every example,
//              0.59-0.72x its primary steps (ambient_occlusion 0.92x), where
//              the relaxed march at its best relax gives 0.73-0.93x.
//   high:      twice the steps (384), a hit threshold 4x tighter (1e-4),
//              8 AO samples, 64 shadow steps, aa 2, the march as default's; within llvmpipe's loop
//              budget (shader.h loop_iterations) with kMaxLights lights.
//   reference: the step limit of the table (4096), hit 1e-5, relax 1 and
//              march 0 (plain sphere tracing),
//              min_step 0, 16 AO samples, 256 shadow steps, every fbm octave
//              with no level of detail, aa 2 (as high: the error is measured
//              per pixel, and the CPU renderer pays aa^2), in double.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "blocks.h"
#include "host_uniforms.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

enum class Quality : uint8_t { Draft, Default, High, Reference };
inline constexpr size_t kQualities = 4;

enum class KnobKind : uint8_t { Integer, Number, Flag };

struct Knob {
  const char* name = "";  // the render block's entry, without "render."
  double (*get)(const RenderSettings&) = nullptr;
  void (*set)(RenderSettings&, double) = nullptr;  // the value is in range (check_knob)
  bool preset = false;                             // whether the presets set it
  std::array<double, kQualities> quality = {};     // its value under each preset, by Quality
  const EntryDecl* decl = nullptr;                 // filled from blocks.h: type, range, default, help

  KnobKind kind() const;
  const EntryRange& range() const { return decl->range; }
  const char* help() const { return decl->doc; }
  double default_value() const { return decl->def[0]; }
};

// Every knob, in the render block's order.
const std::vector<Knob>& knobs();
// name without "render."; nullptr when there is none.
const Knob* find_knob(std::string_view name);
// "" when v is a value of the knob, else "render.steps must be a whole
// number in [1, 4096], got 0.5".
std::string check_knob(const Knob& k, double v);
// Sets the knob named name (without "render.") to v; false with error set to
// what is wrong: no such knob (with the close names), or v out of range.
bool set_knob(RenderSettings& s, std::string_view name, double v, std::string& error);
double knob_value(const RenderSettings& s, const Knob& k);
// "192", "0.0004", "on" / "off" for flags.
std::string format_knob_value(const Knob& k, double v);
// The first knob of s out of its range (check_knob's text), or "".
std::string check_knobs(const RenderSettings& s);

bool parse_quality(std::string_view name, Quality& out);
const char* quality_name(Quality q);  // "draft", "default", "high", "reference"
// Sets every preset knob to the preset's value, and the precision (double
// for reference, float otherwise).
void apply_quality(RenderSettings& s, Quality q);

// What the command line chose: a preset, and --set render.NAME=V in the
// order given (each value checked by check_knob).
struct KnobChoice {
  std::optional<Quality> quality;
  std::vector<std::pair<const Knob*, double>> sets;
};
// A frame's settings before the camera flags: the defaults, the preset and
// the scene's blocks (scene_settings.h) in the precedence above, then the
// sets.
RenderSettings knob_settings(const Scene& scene, const FrameInputs& frame, const KnobChoice& choice);

// Every knob with its kind, range, default and each preset's value, one row
// each, as a Markdown table (`sdfc knobs`).
std::string knob_table();

}  // namespace sdf::render
