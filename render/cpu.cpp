#include "cpu.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <memory>

#include "cells.h"
#include "cpu_steps.h"
#include "interp.h"
#include "parallel.h"
#include "relative.h"
#include "shader.h"
#include "step_bounds.h"
#include "tape.h"

namespace sdf::render {
namespace {

using namespace steps;

constexpr int kTile = 32;

// What every thread shares: the scene's tapes and the frame's values.
template <class T>
struct Job {
  const Scene& scene;
  const RenderSettings& settings;
  const FrameInputs& frame;
  MarchValuesOf<T> m;
  LoopBounds b;
  int width, height;
  Tape dist;
  // A stepped scene's (step_bounds.h kMarchRoot): the distance and the step
  // in one tape, results 0 and 1; empty when the march steps by dist.
  Tape march;
  // The material's field roots in one tape; slot[c] is the result holding
  // component c of (albedo r, g, b, specular, roughness), or -1: base's.
  Tape mat;
  int slot[5] = {-1, -1, -1, -1, -1};
  Mat<T> base;
  Tape bump;
  std::vector<RayPixel>* rays = nullptr;  // CpuOptions::rays
  std::unique_ptr<Cells> cells;           // the distance's pruned tapes; null when not pruning
};

// The cells over the render's reach about the origin (the scene is
// camera-relative), when the tape has choices worth pruning.
template <class T>
std::unique_ptr<Cells> make_cells(const Job<T>& job, size_t from) {
  if (job.dist.code.size() < std::max(from, kShortTape + 1) || !has_choices(job.dist)) return nullptr;
  Evaluator<double> ev(job.dist);
  ev.set_time(job.frame.time);
  for (size_t i = 0; i < job.frame.params.size(); ++i) ev.set_param(i, job.frame.params[i]);
  double reach = render_reach(job.settings, {0, 0, 0});
  if (!std::isfinite(reach)) return nullptr;
  return std::make_unique<Cells>(job.dist, uniforms_of(ev), reach);
}

template <class T>
MarchValuesOf<T> values_of(const RenderSettings& s) {
  if constexpr (std::is_same_v<T, double>) return march_values_double(s);
  else return march_values(s);
}

template <class T>
Job<T> make_job(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame, int w, int h) {
  Job<T> j{.scene = scene, .settings = settings, .frame = frame, .m = values_of<T>(settings),
        .b = loop_bounds(settings, &scene), .width = w, .height = h, .dist = make_tape(scene.ir, scene.distance()),
        .march = {}, .mat = {}, .base = {}, .bump = {}, .rays = nullptr, .cells = nullptr};
  j.base = {.albedo = v3(j.m.mat_color), .ks = j.m.mat_specular, .rough = j.m.mat_roughness};
  MaterialRoots roots = material_roots(scene);
  std::vector<std::vector<double>> frame_values = frame_root_values(scene, frame);
  std::vector<NodeId> nodes;
  auto take = [&](int root, int first_slot) {
    if (root < 0) return;
    const Root& r = scene.roots[static_cast<size_t>(root)];
    for (int c = 0; c < r.size(); ++c) {
      if (!scene.is_field(r)) {
        T v = static_cast<T>(frame_values[static_cast<size_t>(root)][static_cast<size_t>(c)]);
        if (first_slot + c < 3) j.base.albedo[first_slot + c] = v;
        else (first_slot == 3 ? j.base.ks : j.base.rough) = v;
        continue;
      }
      j.slot[first_slot + c] = static_cast<int>(nodes.size());
      nodes.push_back(r.nodes[static_cast<size_t>(c)]);
    }
  };
  take(roots.color, 0);
  take(roots.specular, 3);
  take(roots.roughness, 4);
  if (!nodes.empty()) j.mat = make_tape(scene.ir, nodes);
  if (j.b.bump) j.bump = make_tape(scene.ir, scene.roots[static_cast<size_t>(roots.bump)].nodes[0]);
  if (const Root* m = march_root(scene)) j.march = make_tape(scene.ir, std::vector<NodeId>{m->nodes[0], m->nodes[1]});
  return j;
}

// trace_pixel's helpers (and the Worker's, for its TraceLog).
std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}
template <class T>
std::string vec(Vec<T> v) { return fmt("(%.6g, %.6g, %.6g)", v.x, v.y, v.z); }

// What trace_pixel shows of the first sample's secondary rays, written by
// the Worker as it computes them: each AO sample, each shadow march's steps.
struct TraceLog {
  std::string ao, shadow;
};

// One sample of a pixel: its primary ray and what shading adds to it.
template <class T>
struct Sample {
  Vec<T> rd;
  Ray<T> ray;
  Surface<T> s;
  Vec<T> col;
  bool bad = false;
  // the shadow march towards light `light`
  int light = 0, j = 0;
  Vec<T> l;
  T tmax = 0, k = 0, res = 1, ts = 0;
};

// One thread: its own evaluators and buffers.
template <class T>
class Worker {
 public:
  explicit Worker(const Job<T>& job)
      : job_(job), m_(job.m), dist_(job.dist), march_(job.march), mat_(job.mat), bump_(job.bump) {
    for (Evaluator<T>* ev : {&dist_, &march_, &mat_, &bump_}) {
      ev->set_time(job.frame.time);
      for (size_t i = 0; i < job.frame.params.size(); ++i) ev->set_param(i, job.frame.params[i]);
    }
  }

  void tile(int x0, int y0, Image& img, int w = kTile, int h = kTile);
  // After tile(): the first sample of the tile's first pixel, and the
  // material there.
  const Sample<T>& first() const { return samples_[0]; }
  Mat<T> material_of_first();
  uint64_t evals = 0, primary_steps = 0;
  CellCounts instructions;
  TraceLog* log = nullptr;  // when given, the first sample's AO and shadow rays

 private:
  // The field of ev at pts_ into out_; the distance's through the cells.
  // pts_ into x_, y_, z_, and out_ sized for them; their count.
  size_t load_points() {
    size_t n = pts_.size();
    x_.resize(n), y_.resize(n), z_.resize(n), out_.resize(n);
    for (size_t i = 0; i < n; ++i) x_[i] = pts_[i].x, y_[i] = pts_[i].y, z_[i] = pts_[i].z;
    return n;
  }
  void eval_points(Evaluator<T>& ev, bool count) {
    size_t n = load_points();
    if (&ev == &dist_ && job_.cells) {
      job_.cells->eval(ev, scratch_, x_.data(), y_.data(), z_.data(), n, out_.data(), instructions);
    } else {
      ev.eval(x_.data(), y_.data(), z_.data(), n, out_.data());
      if (&ev == &dist_) instructions.executed += job_.dist.code.size() * n, instructions.full += job_.dist.code.size() * n;
    }
    if (count) evals += n;
  }
  // The distance at pts_ into out_, and the step values there (the march's
  // field: sdf_field): step_, or out_ itself where the scene steps by its
  // distance.
  const std::vector<T>& eval_field() {
    if (job_.march.results.empty()) {
      eval_points(dist_, true);
      return out_;
    }
    size_t n = load_points();
    step_.resize(n);
    T* outs[2] = {out_.data(), step_.data()};
    march_.eval_all(x_.data(), y_.data(), z_.data(), n, outs);
    instructions.executed += job_.march.code.size() * n, instructions.full += job_.march.code.size() * n;
    evals += n;
    return step_;
  }
  void make_rays(int x0, int y0, int w, int h);
  void march();
  void surfaces();
  void normals(const std::vector<uint32_t>& hits);
  void ambient_occlusion(const std::vector<uint32_t>& hits);
  void shadows(const std::vector<uint32_t>& hits);
  bool next_shadow(Sample<T>& s, int from);
  void colours(const std::vector<uint32_t>& hits);
  Vec<T> sample_colour(Sample<T>& s, const Mat<T>* mat);
  void write(int x0, int y0, int w, int h, Image& img);
  bool traced(const Sample<T>& s) const { return log && &s == &samples_[0]; }
  void log_shadow_step(const Sample<T>& s, T d, T t);

  const Job<T>& job_;
  const MarchValuesOf<T>& m_;
  Evaluator<T> dist_, march_, mat_, bump_;
  std::vector<Sample<T>> samples_;
  std::vector<Vec<T>> pts_;
  std::vector<T> x_, y_, z_, out_, step_;
  Cells::Scratch<T> scratch_;
};

// Step 1: the rays of a tile, sample i of pixel (x, y) at samples_[(y * w + x) * samples + i].
template <class T>
void Worker<T>::make_rays(int x0, int y0, int w, int h) {
  int n = job_.b.samples, aa = std::max(1, job_.settings.aa);
  T W = static_cast<T>(job_.width), H = static_cast<T>(job_.height);
  samples_.assign(static_cast<size_t>(w * h * n), Sample<T>{});
  size_t k = 0;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x)
      for (int i = 0; i < n; ++i) {
        T ox = (static_cast<T>(i % aa) + T(0.5)) / static_cast<T>(aa) - T(0.5);
        T oy = (static_cast<T>(i / aa) + T(0.5)) / static_cast<T>(aa) - T(0.5);
        T fx = (static_cast<T>(x) + T(0.5)) + ox;
        T fy = (static_cast<T>(job_.height - 1 - y) + T(0.5)) + oy;
        Sample<T>& s = samples_[k++];
        s.rd = ray_direction(m_, fx, fy, W, H);
        s.ray.omega = m_.relax;
      }
}

// Step 2 for every ray of the tile at once.
template <class T>
void Worker<T>::march() {
  std::vector<uint32_t> active(samples_.size());
  for (uint32_t i = 0; i < active.size(); ++i) active[i] = i;
  Vec<T> eye = v3(m_.eye);
  int max_steps = std::max(1, job_.settings.march.max_steps);
  while (!active.empty()) {
    pts_.resize(active.size());
    for (size_t i = 0; i < active.size(); ++i) {
      const Sample<T>& s = samples_[active[i]];
      pts_[i] = eye + s.rd * s.ray.t;
    }
    const std::vector<T>& step = eval_field();
    size_t keep = 0;
    for (size_t i = 0; i < active.size(); ++i) {
      Ray<T>& r = samples_[active[i]].ray;
      if (march_step(r, out_[i], step[i], m_, max_steps)) active[keep++] = active[i];
      else march_finish(r, m_);
    }
    active.resize(keep);
  }
  for (const Sample<T>& s : samples_) primary_steps += static_cast<uint64_t>(s.ray.steps);
}

// Step 3 (and 4): the normal's taps of every hit in one eval.
template <class T>
void Worker<T>::normals(const std::vector<uint32_t>& hits) {
  int taps = job_.b.normal_taps;
  Vec<T> eye = v3(m_.eye);
  std::vector<T> e(hits.size());
  pts_.resize(hits.size() * static_cast<size_t>(taps));
  for (size_t h = 0; h < hits.size(); ++h) {
    const Sample<T>& s = samples_[hits[h]];
    Vec<T> p = eye + s.rd * s.ray.t;
    e[h] = normal_step(p, s.ray.t, m_);
    for (int j = 0; j < taps; ++j) pts_[h * static_cast<size_t>(taps) + static_cast<size_t>(j)] = p + e[h] * tap<T>(j, taps);
  }
  eval_points(dist_, true);
  for (size_t h = 0; h < hits.size(); ++h) {
    Sample<T>& s = samples_[hits[h]];
    Vec<T> g;
    for (int j = 0; j < taps; ++j) g = g + tap<T>(j, taps) * out_[h * static_cast<size_t>(taps) + static_cast<size_t>(j)];
    s.s.n = finish_normal(g, s.rd);
    s.s.ns = s.s.n;
  }
  if (!job_.b.bump) return;
  pts_.resize(hits.size() * 6);
  for (size_t h = 0; h < hits.size(); ++h) {
    const Sample<T>& s = samples_[hits[h]];
    Vec<T> p = eye + s.rd * s.ray.t;
    for (int j = 0; j < 6; ++j) pts_[h * 6 + static_cast<size_t>(j)] = p + e[h] * tap<T>(j, 6);
  }
  eval_points(bump_, false);
  for (size_t h = 0; h < hits.size(); ++h) {
    Sample<T>& s = samples_[hits[h]];
    Vec<T> g;
    for (int j = 0; j < 6; ++j) g = g + tap<T>(j, 6) * out_[h * 6 + static_cast<size_t>(j)];
    s.s.ns = bump_normal(g, s.s.n, e[h]);
  }
}

// Step 5.
template <class T>
void Worker<T>::ambient_occlusion(const std::vector<uint32_t>& hits) {
  int n = job_.b.ao_samples;
  if (n == 0) return;
  Vec<T> eye = v3(m_.eye);
  pts_.resize(hits.size() * static_cast<size_t>(n));
  for (size_t h = 0; h < hits.size(); ++h) {
    const Sample<T>& s = samples_[hits[h]];
    Vec<T> p = eye + s.rd * s.ray.t;
    for (int j = 0; j < n; ++j)
      pts_[h * static_cast<size_t>(n) + static_cast<size_t>(j)] = p + s.s.n * (static_cast<T>(j + 1) * m_.ao_delta);
  }
  eval_points(dist_, true);
  for (size_t h = 0; h < hits.size(); ++h) {
    Sample<T>& s = samples_[hits[h]];
    T occ = T(0.0), w = T(0.5);
    for (int j = 0; j < n; ++j) {
      T hh = static_cast<T>(j + 1) * m_.ao_delta, d = out_[h * static_cast<size_t>(n) + static_cast<size_t>(j)];
      occ += (hh - d) * w;
      if (traced(s)) log->ao += "  sample " + std::to_string(j + 1) + fmt(" at %.7g along the normal: distance %.7g, weight %.7g\n", hh, d, w);
      w *= T(0.5);
    }
    s.s.ao = clamp01(T(1.0) - m_.ao_strength * occ);
  }
}

// sdf_next_shadow: prepares s's march towards the next light from `from`
// that casts a shadow on it; false when there is none.
template <class T>
bool Worker<T>::next_shadow(Sample<T>& s, int from) {
  Vec<T> p = v3(m_.eye) + s.rd * s.ray.t;
  for (int i = from; i < static_cast<int>(m_.lights.size()); ++i) {
    const LightValues<T>& l = m_.lights[static_cast<size_t>(i)];
    if (l.info[0] == T(2.0) || l.info[2] == T(0.0)) continue;
    s.l = light_dir(l, p, s.tmax, m_);
    s.k = l.info[1];
    if (clamp01(dot(s.s.ns, s.l)) > T(0.0)) {
      s.light = i;
      s.j = 0;
      s.res = T(1.0);
      s.ts = m_.shadow_start;
      if (traced(s))
        log->shadow += "  light " + std::to_string(i) + ": towards " + vec(s.l) + fmt(", up to t %.7g, penumbra k %.7g\n", s.tmax, s.k);
      return true;
    }
  }
  return false;
}

// Step 6: every hit's shadow marches, towards whichever light each is at.
template <class T>
void Worker<T>::shadows(const std::vector<uint32_t>& hits) {
  if (job_.b.shadow_steps == 0) return;
  std::vector<uint32_t> active;
  for (uint32_t h : hits)
    if (next_shadow(samples_[h], 0)) active.push_back(h);
  Vec<T> eye = v3(m_.eye);
  while (!active.empty()) {
    pts_.resize(active.size());
    for (size_t i = 0; i < active.size(); ++i) {
      const Sample<T>& s = samples_[active[i]];
      pts_[i] = (eye + s.rd * s.ray.t) + s.l * s.ts;
    }
    const std::vector<T>& step = eval_field();
    size_t keep = 0;
    for (size_t i = 0; i < active.size(); ++i) {
      Sample<T>& s = samples_[active[i]];
      T d = out_[i], t = s.ts;
      s.res = gmin(s.res, s.k * d / s.ts);
      s.ts += gmin(gmax(step[i], m_.shadow_min_step), m_.shadow_max_step);
      if (traced(s)) log_shadow_step(s, d, t);
      if (s.res >= T(0.001) && s.ts <= s.tmax && ++s.j < job_.b.shadow_steps) {
        active[keep++] = active[i];
        continue;
      }
      s.s.sh[s.light] = clamp01(s.res);
      if (traced(s)) log->shadow += "    light " + std::to_string(s.light) + fmt(": shadow %.7g\n", s.s.sh[s.light]);
      if (next_shadow(s, s.light + 1)) active[keep++] = active[i];
    }
    active.resize(keep);
  }
}

// One shadow step of the traced sample, as shadows() took it: where it
// evaluated (t), the distance there and the penumbra so far.
template <class T>
void Worker<T>::log_shadow_step(const Sample<T>& s, T d, T t) {
  log->shadow += fmt("    step %3.0f  t %-12.7g d %-13.7g", s.j + 1, t, d) + fmt("penumbra %.7g\n", s.res);
}

// sdf_sample after the march: the sample's colour in the view, linear.
template <class T>
Vec<T> Worker<T>::sample_colour(Sample<T>& s, const Mat<T>* mat) {
  const Ray<T>& r = s.ray;
  s.bad = (r.cls & kPixelNonFinite) != 0;
  bool hit = (r.cls & kPixelHit) != 0;
  switch (job_.settings.view) {
    case View::Steps:
    {
      if (r.cls & kPixelOvershoot) return {T(1.0), T(1.0), T(1.0)};
      V3 c = heat(static_cast<float>(r.steps) / static_cast<float>(std::max(1, job_.settings.march.max_steps)));
      return {c.x, c.y, c.z};
    }
    case View::Ray: return {};  // write() encodes the ray
    case View::Depth: {
      T v = hit ? T(1.0) - r.t / m_.far : T(0.0);
      return {v, v, v};
    }
    case View::Stats:
    case View::Shaded:
    case View::Normals:
    case View::Ao:
    case View::Shadow:
    case View::Material: break;
  }
  if (!hit) return job_.settings.view == View::Shaded ? sky(s.rd, m_) : Vec<T>{};
  Vec<T> p = v3(m_.eye) + s.rd * r.t;
  T shadow;
  Vec<T> col = shade(p, s.rd, r.t, s.s, *mat, m_, job_.settings.lighting.specular, job_.settings.lighting.fog, shadow);
  if (job_.settings.view == View::Normals) col = s.s.ns * T(0.5) + Vec<T>{T(0.5), T(0.5), T(0.5)};
  if (job_.settings.view == View::Ao) col = Vec<T>{1, 1, 1} * exact_grey(s.s.ao);
  if (job_.settings.view == View::Shadow) col = Vec<T>{1, 1, 1} * exact_grey(shadow);
  if (job_.settings.view == View::Material) col = mat->albedo;
  s.bad = s.bad || not_finite(col.x) || not_finite(col.y) || not_finite(col.z);
  return col;
}

// Step 7 for every sample: materials of the hits in one eval, then colours.
template <class T>
void Worker<T>::colours(const std::vector<uint32_t>& hits) {
  std::vector<Mat<T>> mats(hits.size(), job_.base);
  if (!job_.mat.results.empty()) {
    size_t n = hits.size();
    x_.resize(n), y_.resize(n), z_.resize(n);
    for (size_t h = 0; h < n; ++h) {
      const Sample<T>& s = samples_[hits[h]];
      Vec<T> p = v3(m_.eye) + s.rd * s.ray.t;
      x_[h] = p.x, y_[h] = p.y, z_[h] = p.z;
    }
    std::vector<std::vector<T>> res(job_.mat.results.size(), std::vector<T>(n));
    std::vector<T*> outs;
    for (auto& v : res) outs.push_back(v.data());
    mat_.eval_all(x_.data(), y_.data(), z_.data(), n, outs.data());
    for (size_t h = 0; h < n; ++h)
      for (int c = 0; c < 5; ++c) {
        if (job_.slot[c] < 0) continue;
        T v = res[static_cast<size_t>(job_.slot[c])][h];
        if (c < 3) mats[h].albedo[c] = v;
        else (c == 3 ? mats[h].ks : mats[h].rough) = v;
      }
  }
  size_t next = 0;
  for (uint32_t i = 0; i < samples_.size(); ++i) {
    const Mat<T>* mat = next < hits.size() && hits[next] == i ? &mats[next++] : &job_.base;
    samples_[i].col = sample_colour(samples_[i], mat);
  }
}

template <class T>
Mat<T> Worker<T>::material_of_first() {
  Mat<T> mat = job_.base;
  if (job_.mat.results.empty()) return mat;
  Vec<T> p = v3(m_.eye) + samples_[0].rd * samples_[0].ray.t;
  std::vector<T> res(job_.mat.results.size());
  std::vector<T*> outs;
  for (T& v : res) outs.push_back(&v);
  mat_.eval_all(&p.x, &p.y, &p.z, 1, outs.data());
  for (int c = 0; c < 5; ++c) {
    if (job_.slot[c] < 0) continue;
    T v = res[static_cast<size_t>(job_.slot[c])];
    if (c < 3) mat.albedo[c] = v;
    else (c == 3 ? mat.ks : mat.rough) = v;
  }
  return mat;
}

template <class T>
void Worker<T>::surfaces() {
  std::vector<uint32_t> hits;
  if (job_.b.surface)
    for (uint32_t i = 0; i < samples_.size(); ++i)
      if (samples_[i].ray.cls & kPixelHit) hits.push_back(i);
  if (!hits.empty()) {
    normals(hits);
    ambient_occlusion(hits);
    shadows(hits);
  }
  colours(hits);
}

// The ray view's pixel (settings.h): t / far in 24-bit fixed point, the
// class bits in A.
template <class T>
void write_ray(uint8_t* px, const Ray<T>& r, T far) {
  T f = clamp01(r.t / far) * T(16777216.0);
  uint32_t q = std::min(static_cast<uint32_t>(f), kRayUnit - 1);
  px[0] = static_cast<uint8_t>(q >> 16), px[1] = static_cast<uint8_t>((q >> 8) & 255);
  px[2] = static_cast<uint8_t>(q & 255), px[3] = static_cast<uint8_t>(r.cls);
}

// main() of march.glsl: the samples' average, gamma, the NaN colour, the
// legend of the steps view, the stats and ray views' bytes; and the direct
// ray output.
template <class T>
void Worker<T>::write(int x0, int y0, int w, int h, Image& img) {
  const RenderSettings& st = job_.settings;
  int n = job_.b.samples;
  float W = static_cast<float>(job_.width), H = static_cast<float>(job_.height);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      size_t at = static_cast<size_t>(y0 + y) * static_cast<size_t>(job_.width) + static_cast<size_t>(x0 + x);
      uint8_t* px = &img.rgba[at * 4];
      const Sample<T>* s = &samples_[static_cast<size_t>((y * w + x) * n)];
      if (job_.rays) (*job_.rays)[at] = {.t = static_cast<double>(s[0].ray.t), .cls = static_cast<uint8_t>(s[0].ray.cls)};
      float fx = static_cast<float>(x0 + x) + 0.5f, fy = static_cast<float>(job_.height - 1 - (y0 + y)) + 0.5f;
      Vec<T> col;
      bool bad = false;
      float hs = gmax(2.0f, std::floor(H / 16.0f));
      if (st.view == View::Steps && fy < hs) {
        V3 c = legend(fx, fy, hs, W, std::max(1, st.march.max_steps));
        col = {c.x, c.y, c.z};
      } else {
        for (int i = 0; i < n; ++i) {
          col = col + s[i].col;
          bad = bad || s[i].bad;
        }
        if (st.view == View::Stats) {
          int cls = s[0].ray.cls | (bad ? kPixelNonFinite : 0);
          px[0] = static_cast<uint8_t>(s[0].ray.steps & 255), px[1] = static_cast<uint8_t>(s[0].ray.steps >> 8);
          px[2] = static_cast<uint8_t>(cls), px[3] = 255;
          continue;
        }
        if (st.view == View::Ray) {
          write_ray(px, s[0].ray, m_.far);
          continue;
        }
        col = col / static_cast<T>(n);
        if (st.view == View::Shaded || st.view == View::Material)
          col = {std::pow(clamp01(col.x), m_.inv_gamma), std::pow(clamp01(col.y), m_.inv_gamma),
                 std::pow(clamp01(col.z), m_.inv_gamma)};
      }
      if (bad || not_finite(col.x) || not_finite(col.y) || not_finite(col.z)) {
        px[0] = kNanColor[0], px[1] = kNanColor[1], px[2] = kNanColor[2], px[3] = 255;
        continue;
      }
      px[0] = unorm8(col.x), px[1] = unorm8(col.y), px[2] = unorm8(col.z), px[3] = 255;
    }
}

template <class T>
void Worker<T>::tile(int x0, int y0, Image& img, int tw, int th) {
  int w = std::min(tw, job_.width - x0), h = std::min(th, job_.height - y0);
  make_rays(x0, y0, w, h);
  march();
  surfaces();
  write(x0, y0, w, h, img);
}


// The value of every IR node at one point (in T, as the renderer sees it).
template <class T>
class NodeValues {
 public:
  explicit NodeValues(const Scene& s, const FrameInputs& frame) : s_(s) {
    std::vector<NodeId> all(s.ir.size());
    for (NodeId i = 0; i < all.size(); ++i) all[i] = i;
    tape_ = make_tape(s.ir, all);
    ev_ = std::make_unique<Evaluator<T>>(tape_);
    ev_->set_time(frame.time);
    for (size_t i = 0; i < frame.params.size(); ++i) ev_->set_param(i, frame.params[i]);
    values_.resize(all.size());
  }
  void at(Vec<T> p) {
    std::vector<T*> outs;
    for (T& v : values_) outs.push_back(&v);
    ev_->eval_all(&p.x, &p.y, &p.z, 1, outs.data());
  }
  // From the distance down through min and max to the operand that gave
  // their value: "min -> %12 max -> %9", and the node it ends at.
  NodeId decider(std::string& path) const {
    NodeId id = s_.distance();
    for (int guard = 0; guard < 100000; ++guard) {
      const Node& n = s_.ir.node(id);
      if (n.op != Op::Min && n.op != Op::Max) break;
      NodeId next = values_[n.a] == values_[id] ? n.a : n.b;
      path += std::string(op_info(n.op).name) + " -> %" + std::to_string(next) + " ";
      id = next;
    }
    return id;
  }
  std::string describe(NodeId id) const {
    std::string out = "%" + std::to_string(id) + " " + op_info(s_.ir.node(id).op).name;
    if (id < s_.node_span.size() && s_.node_span[id].end > s_.node_span[id].begin)
      out += " at bytes " + std::to_string(s_.node_span[id].begin) + ".." + std::to_string(s_.node_span[id].end);
    return out;
  }

 private:
  const Scene& s_;
  Tape tape_;
  std::unique_ptr<Evaluator<T>> ev_;
  std::vector<T> values_;
};

// The primary ray's steps, one line each.
template <class T>
std::string trace_steps(const Job<T>& job, const Sample<T>& first) {
  NodeValues<T> nodes(job.scene, job.frame);
  Ray<T> r;
  r.omega = job.m.relax;
  Vec<T> eye = v3(job.m.eye);
  std::string out = "primary ray: eye " + vec(eye) + ", direction " + vec(first.rd) + "\n";
  for (bool go = true; go;) {
    Vec<T> p = eye + first.rd * r.t;
    nodes.at(p);
    bool stepped = !job.march.results.empty();
    Evaluator<T> ev(stepped ? job.march : job.dist);
    ev.set_time(job.frame.time);
    for (size_t i = 0; i < job.frame.params.size(); ++i) ev.set_param(i, job.frame.params[i]);
    T d = 0, v = 0;
    T* outs[2] = {&d, &v};
    if (stepped) ev.eval_all(&p.x, &p.y, &p.z, 1, outs);
    else d = v = ev.eval_one(p.x, p.y, p.z);
    T t = r.t;
    go = march_step(r, d, v, job.m, std::max(1, job.settings.march.max_steps));
    std::string path;
    NodeId id = nodes.decider(path);
    out += fmt("  step %3.0f  t %-12.7g d %-13.7g", r.steps, t, d) + (stepped ? fmt("step %-13.7g", v) : "") + path +
           "decided by " + nodes.describe(id) + "\n";
  }
  march_finish(r, job.m);
  out += fmt("  %.0f steps, t %.7g:", r.steps, r.t);
  const std::pair<int, const char*> classes[] = {{kPixelHit, "hit"}, {kPixelOutOfSteps, "out of steps"},
      {kPixelOvershoot, "overshoot"}, {kPixelNonFinite, "NaN distance"}, {kPixelInside, "inside a solid"}};
  bool any = false;
  for (auto [bit, name] : classes)
    if (r.cls & bit) out += std::string(" ") + name, any = true;
  return out + (any ? "\n" : " miss (sky)\n");
}

template <class T>
std::string trace_in(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame, int width,
                     int height, int x, int y) {
  RenderSettings st = settings;
  if (st.view == View::Stats) st.view = View::Shaded;
  Job<T> job = make_job<T>(scene, st, frame, width, height);
  Image img{width, height, std::vector<uint8_t>(static_cast<size_t>(width) * static_cast<size_t>(height) * 4)};
  Worker<T> worker(job);
  TraceLog log;
  worker.log = &log;
  worker.tile(x, y, img, 1, 1);
  const Sample<T>& s = worker.first();
  std::string out = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") of " + std::to_string(width) + "x" +
                    std::to_string(height) + ", its first sample:\n" + trace_steps(job, s);
  if (s.ray.cls & kPixelHit) {
    Vec<T> p = v3(job.m.eye) + s.rd * s.ray.t;
    Mat<T> mat = worker.material_of_first();
    out += "hit point " + vec(p) + "\nnormal " + vec(s.s.n) + (job.b.bump ? ", bumped " + vec(s.s.ns) : "") + "\n";
    out += "material: albedo " + vec(mat.albedo) + fmt(", specular %.4g, roughness %.4g\n", mat.ks, mat.rough);
    out += fmt("ambient occlusion %.4f\n", s.s.ao) + (job.b.ao_samples ? "" : "(AO off)\n");
    if (job.b.ao_samples)
      out += fmt("  ao = clamp(1 - %.7g * sum of weight * (offset - distance), 0, 1) over:\n", job.m.ao_strength) + log.ao;
    out += job.b.shadow_steps ? "shadow rays (towards each light that casts a shadow and faces the hit):\n" + log.shadow
                              : "(shadows off)\n";
    Terms<T> terms;
    T shadow;
    shade(p, s.rd, s.ray.t, s.s, mat, job.m, st.lighting.specular, st.lighting.fog, shadow, &terms);
    for (size_t i = 0; i < job.m.lights.size(); ++i) {
      const LightValues<T>& l = job.m.lights[i];
      const char* kind = l.info[0] == T(2.0) ? "sky" : l.info[0] == T(1.0) ? "point" : "directional";
      out += "light " + std::to_string(i) + " (" + kind + "): " +
             (l.info[0] == T(2.0) ? fmt("hemisphere term %.4f (times AO)\n", terms.dif[i])
                                : fmt("diffuse %.4f, shadow %.4f\n", terms.dif[i], s.s.sh[i]));
    }
    out += "diffuse light " + vec(terms.lin) + ", specular " + vec(terms.spe) + "\n";
    T fog = st.lighting.fog ? T(1.0) - std::exp(-job.m.fog_density * s.ray.t * s.ray.t) : T(0.0);
    out += fmt("fog %.4f\n", fog);
  }
  const uint8_t* px = &img.rgba[(static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 4];
  out += fmt("final colour (%.0f, %.0f, %.0f)", px[0], px[1], px[2]) + " in the " + view_name(st.view) + " view";
  if (st.aa > 1) out += " (all " + std::to_string(st.aa * st.aa) + " samples)";
  return out + "\n";
}


// While a render's workers draw, a signal asks them to stop (image.h);
// disarmed however they end, an exception included.
struct Armed {
  explicit Armed(Cancel* c) : cancel(c) {
    if (cancel) cancel->armed.store(1);
  }
  ~Armed() {
    if (cancel) cancel->armed.store(0);
  }
  Armed(const Armed&) = delete;
  Armed& operator=(const Armed&) = delete;
  Cancel* cancel;
};

template <class T>
std::optional<Image> render_in(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame,
                               const CpuOptions& opt) {
  CpuOptions o = opt;
  o.width = std::max(0, o.width), o.height = std::max(0, o.height);
  Job<T> job = make_job<T>(scene, settings, frame, o.width, o.height);
  if (o.prune) job.cells = make_cells(job, o.prune_from);
  size_t pixels = static_cast<size_t>(o.width) * static_cast<size_t>(o.height);
  if (o.rays) o.rays->assign(pixels, RayPixel{});
  job.rays = o.rays;
  Image img{o.width, o.height, std::vector<uint8_t>(pixels * 4)};
  int tiles_x = (o.width + kTile - 1) / kTile, tiles_y = (o.height + kTile - 1) / kTile;
  int tiles = tiles_x * tiles_y;
  size_t threads = worker_count(static_cast<size_t>(tiles), static_cast<unsigned>(std::max(0, o.threads)));
  std::atomic<int> next{0};
  std::atomic<bool> stopped{false};
  std::atomic<uint64_t> evals{0}, steps{0}, executed{0}, full{0};
  auto work = [&](size_t) {
    Worker<T> worker(job);
    for (int t; (t = next.fetch_add(1)) < tiles;) {
      if (o.cancel && o.cancel->requested.load() != 0) {
        stopped = true;
        break;
      }
      worker.tile((t % tiles_x) * kTile, (t / tiles_x) * kTile, img);
    }
    evals += worker.evals;
    steps += worker.primary_steps;
    executed += worker.instructions.executed;
    full += worker.instructions.full;
  };
  {
    Armed armed(o.cancel);
    run_parallel(threads, work);
  }
  if (stopped) return std::nullopt;
  if (o.counters) {
    *o.counters = {.field_evals = evals.load(), .primary_steps = steps.load(), .instructions = executed.load(),
                   .full_instructions = full.load(), .full_tape = job.dist.code.size()};
    if (job.cells) {
      o.counters->cells = job.cells->cells();
      o.counters->shortest_tape = job.cells->shortest() == SIZE_MAX ? 0 : job.cells->shortest();
      o.counters->longest_tape = job.cells->longest();
    }
  }
  return img;
}

}  // namespace

std::string trace_pixel(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame, int width,
                        int height, int x, int y) {
  if (x < 0 || y < 0 || x >= width || y >= height) return "pixel outside the image\n";
  if (settings.precision == Precision::Double) return trace_in<double>(scene, settings, frame, width, height, x, y);
  return trace_in<float>(scene, settings, frame, width, height, x, y);
}

std::optional<Image> render_cpu(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame,
                                const CpuOptions& options) {
  if (settings.precision == Precision::Double) return render_in<double>(scene, settings, frame, options);
  return render_in<float>(scene, settings, frame, options);
}

}  // namespace sdf::render
