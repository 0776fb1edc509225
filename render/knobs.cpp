#include "knobs.h"

#include <cassert>
#include <cmath>
#include <type_traits>

#include "diagnostics.h"
#include "scene_settings.h"
#include "source.h"

namespace sdf::render {
namespace {

template <class T>
T from_double(double v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v != 0;
  } else if constexpr (std::is_integral_v<T> || std::is_enum_v<T>) {
    return static_cast<T>(std::lround(v));
  } else {
    return v;
  }
}

// A row: the knob's name and the RenderSettings field it reads and writes.
#define SDF_KNOB(NAME, FIELD, ...)                                                         \
  Knob {                                                                                   \
    .name = NAME, .get = [](const RenderSettings& s) { return static_cast<double>(s.FIELD); }, \
    .set = [](RenderSettings& s, double v) { s.FIELD = from_double<decltype(s.FIELD)>(v); }, __VA_ARGS__ \
  }

// The presets' values, by Quality: draft, default, high, reference (knobs.h
// says why). The default column is settings.h's default (knobs_test).
using Q = std::array<double, kQualities>;

std::vector<Knob> rows() {
  return {
      SDF_KNOB("steps", march.max_steps, .preset = true, .quality = Q{96, 192, 384, 4096}),
      SDF_KNOB("hit", march.hit_eps, .preset = true, .quality = Q{1.6e-3, 4e-4, 1e-4, 1e-5}),
      SDF_KNOB("hit_floor", march.hit_floor),
      SDF_KNOB("relax", march.relax, .preset = true, .quality = Q{1.9, 1.9, 1.9, 1}),
      SDF_KNOB("march", march.method, .preset = true, .quality = Q{1, 1, 1, 0}),
      SDF_KNOB("min_step", march.min_step, .preset = true, .quality = Q{0, 0, 0, 0}),
      SDF_KNOB("far", march.far),
      SDF_KNOB("step_scale", march.step_scale),
      SDF_KNOB("lipschitz", march.lipschitz),
      SDF_KNOB("normal_eps", lighting.normal_eps),
      SDF_KNOB("normal_taps", lighting.normal_taps, .preset = true, .quality = Q{4, 6, 6, 6}),
      SDF_KNOB("ao", lighting.ao),
      SDF_KNOB("ao_samples", lighting.ao_samples, .preset = true, .quality = Q{3, 5, 8, 16}),
      SDF_KNOB("ao_delta", lighting.ao_delta),
      SDF_KNOB("ao_strength", lighting.ao_strength),
      SDF_KNOB("shadows", lighting.shadows),
      SDF_KNOB("shadow_steps", lighting.shadow_steps, .preset = true, .quality = Q{16, 32, 64, 256}),
      SDF_KNOB("shadow_softness", lighting.shadow_softness),
      SDF_KNOB("shadow_start", lighting.shadow_start),
      SDF_KNOB("shadow_min_step", lighting.shadow_min_step),
      SDF_KNOB("shadow_max_step", lighting.shadow_max_step),
      SDF_KNOB("octaves", detail.max_octaves, .preset = true, .quality = Q{6, 16, 16, 16}),
      SDF_KNOB("lod", detail.lod, .preset = true, .quality = Q{1, 1, 1, 0}),
      SDF_KNOB("aa", aa, .preset = true, .quality = Q{1, 1, 2, 2}),
      SDF_KNOB("specular", lighting.specular),
      SDF_KNOB("fog", lighting.fog),
      SDF_KNOB("bump", lighting.bump),
      SDF_KNOB("gamma", lighting.gamma),
  };
}
#undef SDF_KNOB

// The rows joined with the checker's declarations. A row without one is a
// programming error that knobs_test reports; it is left out, not followed.
std::vector<Knob> make_knobs() {
  std::vector<Knob> out;
  for (Knob k : rows()) {
    k.decl = find_entry(BlockKind::Render, k.name);
    assert(k.decl && "a knob without a render block entry");
    if (k.decl) out.push_back(k);
  }
  return out;
}

constexpr const char* kQualityNames[] = {"draft", "default", "high", "reference"};

std::string unknown_knob(std::string_view name) {
  std::vector<std::string_view> names;
  for (const Knob& k : knobs()) names.push_back(k.name);
  std::string msg = "there is no render knob '" + std::string(name) + "'";
  std::string_view guess = closest_name(name, names);
  if (!guess.empty()) return msg + " (did you mean 'render." + std::string(guess) + "'?)";
  std::string all;
  for (std::string_view n : names) all += (all.empty() ? "" : ", ") + std::string(n);
  return msg + "; the knobs are " + all + " (sdfc knobs lists them)";
}

}  // namespace

KnobKind Knob::kind() const {
  switch (decl->type) {
    case EntryType::Int: return KnobKind::Integer;
    case EntryType::Flag: return KnobKind::Flag;
    case EntryType::Float:
    case EntryType::Vec3: return KnobKind::Number;
  }
  return KnobKind::Number;
}

const std::vector<Knob>& knobs() {
  static const std::vector<Knob> table = make_knobs();
  return table;
}

const Knob* find_knob(std::string_view name) {
  for (const Knob& k : knobs())
    if (name == k.name) return &k;
  return nullptr;
}

std::string check_knob(const Knob& k, double v) {
  bool whole = k.kind() != KnobKind::Number;
  if (k.range().contains(v) && (!whole || v == std::floor(v))) return "";
  std::string want = k.kind() == KnobKind::Flag ? "0 or 1" : k.range().text();
  if (k.kind() == KnobKind::Integer && k.range().n_choices == 0) want = "a whole number " + want;
  return "render." + std::string(k.name) + " must be " + want + ", got " + number_text(v);
}

bool set_knob(RenderSettings& s, std::string_view name, double v, std::string& error) {
  const Knob* k = find_knob(name);
  error = k ? check_knob(*k, v) : unknown_knob(name);
  if (!error.empty()) return false;
  k->set(s, v);
  return true;
}

double knob_value(const RenderSettings& s, const Knob& k) { return k.get(s); }

std::string format_knob_value(const Knob& k, double v) {
  if (k.kind() == KnobKind::Flag) return v != 0 ? "on" : "off";
  return number_text(v);
}

std::string check_knobs(const RenderSettings& s) {
  for (const Knob& k : knobs())
    if (std::string e = check_knob(k, k.get(s)); !e.empty()) return e;
  return "";
}

bool parse_quality(std::string_view name, Quality& out) {
  for (size_t i = 0; i < kQualities; ++i)
    if (name == kQualityNames[i]) {
      out = static_cast<Quality>(i);
      return true;
    }
  return false;
}

const char* quality_name(Quality q) { return kQualityNames[static_cast<size_t>(q)]; }

void apply_quality(RenderSettings& s, Quality q) {
  for (const Knob& k : knobs())
    if (k.preset) k.set(s, k.quality[static_cast<size_t>(q)]);
  s.precision = q == Quality::Reference ? Precision::Double : Precision::Float;
}

RenderSettings knob_settings(const Scene& scene, const FrameInputs& frame, const KnobChoice& choice) {
  RenderSettings s;
  bool reference = choice.quality == Quality::Reference;
  if (choice.quality && !reference) apply_quality(s, *choice.quality);
  apply_scene_blocks(scene, frame, s);
  if (reference) apply_quality(s, Quality::Reference);
  for (auto [k, v] : choice.sets) k->set(s, v);
  return s;
}

std::string knob_table() {
  std::string out = "| knob | kind | range | default | draft | high | reference | what it does |\n";
  out += "|---|---|---|---|---|---|---|---|\n";
  const char* kinds[] = {"integer", "number", "flag"};
  for (const Knob& k : knobs()) {
    std::string range = k.kind() == KnobKind::Flag ? "0 or 1" : k.range().text();
    out += "| render." + std::string(k.name) + " | " + kinds[static_cast<int>(k.kind())] + " | " + range + " | " +
           format_knob_value(k, k.default_value());
    for (Quality q : {Quality::Draft, Quality::High, Quality::Reference})
      out += " | " + (k.preset ? format_knob_value(k, k.quality[static_cast<size_t>(q)]) : std::string("-"));
    out += " | " + std::string(k.help()) + " |\n";
  }
  return out + "\nA preset sets the knobs with a value in its column; '-' leaves the default or the scene's value.\n"
               "reference also renders in double precision on the cpu backend.\n";
}

}  // namespace sdf::render
