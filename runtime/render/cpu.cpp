#include "cpu.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <memory>
#include <thread>

#include "cpu_steps.h"
#include "interp.h"
#include "shader.h"
#include "tape.h"

namespace sdf::render {
namespace {

using namespace steps;

constexpr int kTile = 32;

// What every thread shares: the scene's tapes and the frame's values.
struct Job {
  const Scene& scene;
  const RenderSettings& settings;
  const FrameInputs& frame;
  MarchValues m;
  LoopBounds b;
  int width, height;
  Tape dist;
  // The material's field roots in one tape; slot[c] is the result holding
  // component c of (albedo r, g, b, specular, roughness), or -1: base's.
  Tape mat;
  int slot[5] = {-1, -1, -1, -1, -1};
  Mat base;
  Tape bump;
};

Job make_job(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame, int w, int h) {
  Job j{.scene = scene, .settings = settings, .frame = frame, .m = march_values(settings),
        .b = loop_bounds(settings, &scene), .width = w, .height = h, .dist = make_tape(scene.ir, scene.distance()),
        .mat = {}, .base = {}, .bump = {}};
  j.base = {.albedo = v3(j.m.mat_color), .ks = j.m.mat_specular, .rough = j.m.mat_roughness};
  MaterialRoots roots = material_roots(scene);
  std::vector<std::vector<double>> frame_values = frame_root_values(scene, frame);
  std::vector<NodeId> nodes;
  auto take = [&](int root, int first_slot) {
    if (root < 0) return;
    const Root& r = scene.roots[static_cast<size_t>(root)];
    for (int c = 0; c < r.size(); ++c) {
      if (!scene.is_field(r)) {
        float v = static_cast<float>(frame_values[static_cast<size_t>(root)][static_cast<size_t>(c)]);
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
  return j;
}

// One sample of a pixel: its primary ray and what shading adds to it.
struct Sample {
  V3 rd;
  Ray ray;
  Surface s;
  V3 col;
  bool bad = false;
  // the shadow march towards light `light`
  int light = 0, j = 0;
  V3 l;
  float tmax = 0, k = 0, res = 1, ts = 0;
};

// One thread: its own evaluators and buffers.
class Worker {
 public:
  explicit Worker(const Job& job)
      : job_(job), m_(job.m), dist_(job.dist), mat_(job.mat), bump_(job.bump) {
    for (Evaluator<float>* ev : {&dist_, &mat_, &bump_}) {
      ev->set_time(job.frame.time);
      for (size_t i = 0; i < job.frame.params.size(); ++i) ev->set_param(i, job.frame.params[i]);
    }
  }

  void tile(int x0, int y0, Image& img, int w = kTile, int h = kTile);
  // After tile(): the first sample of the tile's first pixel, and the
  // material there.
  const Sample& first() const { return samples_[0]; }
  Mat material_of_first();
  uint64_t evals = 0, primary_steps = 0;

 private:
  // The distance at pts_ into out_.
  void eval_points(Evaluator<float>& ev, bool count) {
    size_t n = pts_.size();
    x_.resize(n), y_.resize(n), z_.resize(n), out_.resize(n);
    for (size_t i = 0; i < n; ++i) x_[i] = pts_[i].x, y_[i] = pts_[i].y, z_[i] = pts_[i].z;
    ev.eval(x_.data(), y_.data(), z_.data(), n, out_.data());
    if (count) evals += n;
  }
  void make_rays(int x0, int y0, int w, int h);
  void march();
  void surfaces();
  void normals(const std::vector<uint32_t>& hits);
  void ambient_occlusion(const std::vector<uint32_t>& hits);
  void shadows(const std::vector<uint32_t>& hits);
  bool next_shadow(Sample& s, int from);
  void colours(const std::vector<uint32_t>& hits);
  V3 sample_colour(Sample& s, const Mat* mat);
  void write(int x0, int y0, int w, int h, Image& img);

  const Job& job_;
  const MarchValues& m_;
  Evaluator<float> dist_, mat_, bump_;
  std::vector<Sample> samples_;
  std::vector<V3> pts_;
  std::vector<float> x_, y_, z_, out_;
};

// Step 1: the rays of a tile, sample i of pixel (x, y) at samples_[(y * w + x) * samples + i].
void Worker::make_rays(int x0, int y0, int w, int h) {
  int n = job_.b.samples, aa = std::max(1, job_.settings.aa);
  float W = static_cast<float>(job_.width), H = static_cast<float>(job_.height);
  samples_.assign(static_cast<size_t>(w * h * n), Sample{});
  size_t k = 0;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x)
      for (int i = 0; i < n; ++i) {
        float ox = (static_cast<float>(i % aa) + 0.5f) / static_cast<float>(aa) - 0.5f;
        float oy = (static_cast<float>(i / aa) + 0.5f) / static_cast<float>(aa) - 0.5f;
        float fx = (static_cast<float>(x) + 0.5f) + ox;
        float fy = (static_cast<float>(job_.height - 1 - y) + 0.5f) + oy;
        float ux = (2.0f * fx - W) / H, uy = (2.0f * fy - H) / H;
        Sample& s = samples_[k++];
        s.rd = normalize(ux * v3(m_.right) + uy * v3(m_.up) + v3(m_.forward));
        s.ray.omega = m_.relax;
      }
}

// Step 2 for every ray of the tile at once.
void Worker::march() {
  std::vector<uint32_t> active(samples_.size());
  for (uint32_t i = 0; i < active.size(); ++i) active[i] = i;
  V3 eye = v3(m_.eye);
  int max_steps = std::max(1, job_.settings.march.max_steps);
  while (!active.empty()) {
    pts_.resize(active.size());
    for (size_t i = 0; i < active.size(); ++i) {
      const Sample& s = samples_[active[i]];
      pts_[i] = eye + s.rd * s.ray.t;
    }
    eval_points(dist_, true);
    size_t keep = 0;
    for (size_t i = 0; i < active.size(); ++i) {
      Ray& r = samples_[active[i]].ray;
      if (march_step(r, out_[i], m_, max_steps)) active[keep++] = active[i];
      else march_finish(r, m_);
    }
    active.resize(keep);
  }
  for (const Sample& s : samples_) primary_steps += static_cast<uint64_t>(s.ray.steps);
}

// Step 3 (and 4): the normal's taps of every hit in one eval.
void Worker::normals(const std::vector<uint32_t>& hits) {
  int taps = job_.b.normal_taps;
  V3 eye = v3(m_.eye);
  std::vector<float> e(hits.size());
  pts_.resize(hits.size() * static_cast<size_t>(taps));
  for (size_t h = 0; h < hits.size(); ++h) {
    const Sample& s = samples_[hits[h]];
    V3 p = eye + s.rd * s.ray.t;
    e[h] = normal_step(p, s.ray.t, m_);
    for (int j = 0; j < taps; ++j) pts_[h * static_cast<size_t>(taps) + static_cast<size_t>(j)] = p + e[h] * tap(j, taps);
  }
  eval_points(dist_, true);
  for (size_t h = 0; h < hits.size(); ++h) {
    Sample& s = samples_[hits[h]];
    V3 g;
    for (int j = 0; j < taps; ++j) g = g + tap(j, taps) * out_[h * static_cast<size_t>(taps) + static_cast<size_t>(j)];
    s.s.n = finish_normal(g, s.rd);
    s.s.ns = s.s.n;
  }
  if (!job_.b.bump) return;
  pts_.resize(hits.size() * 6);
  for (size_t h = 0; h < hits.size(); ++h) {
    const Sample& s = samples_[hits[h]];
    V3 p = eye + s.rd * s.ray.t;
    for (int j = 0; j < 6; ++j) pts_[h * 6 + static_cast<size_t>(j)] = p + e[h] * tap(j, 6);
  }
  eval_points(bump_, false);
  for (size_t h = 0; h < hits.size(); ++h) {
    Sample& s = samples_[hits[h]];
    V3 g;
    for (int j = 0; j < 6; ++j) g = g + tap(j, 6) * out_[h * 6 + static_cast<size_t>(j)];
    s.s.ns = bump_normal(g, s.s.n, e[h]);
  }
}

// Step 5.
void Worker::ambient_occlusion(const std::vector<uint32_t>& hits) {
  int n = job_.b.ao_samples;
  if (n == 0) return;
  V3 eye = v3(m_.eye);
  pts_.resize(hits.size() * static_cast<size_t>(n));
  for (size_t h = 0; h < hits.size(); ++h) {
    const Sample& s = samples_[hits[h]];
    V3 p = eye + s.rd * s.ray.t;
    for (int j = 0; j < n; ++j)
      pts_[h * static_cast<size_t>(n) + static_cast<size_t>(j)] = p + s.s.n * (static_cast<float>(j + 1) * m_.ao_delta);
  }
  eval_points(dist_, true);
  for (size_t h = 0; h < hits.size(); ++h) {
    Sample& s = samples_[hits[h]];
    float occ = 0.0f, w = 0.5f;
    for (int j = 0; j < n; ++j) {
      float hh = static_cast<float>(j + 1) * m_.ao_delta;
      occ += (hh - out_[h * static_cast<size_t>(n) + static_cast<size_t>(j)]) * w;
      w *= 0.5f;
    }
    s.s.ao = clamp01(1.0f - m_.ao_strength * occ);
  }
}

// sdf_next_shadow: prepares s's march towards the next light from `from`
// that casts a shadow on it; false when there is none.
bool Worker::next_shadow(Sample& s, int from) {
  V3 p = v3(m_.eye) + s.rd * s.ray.t;
  for (int i = from; i < static_cast<int>(m_.lights.size()); ++i) {
    const ShaderLight& l = m_.lights[static_cast<size_t>(i)];
    if (l.info[0] == 2.0f || l.info[2] == 0.0f) continue;
    s.l = light_dir(l, p, s.tmax, m_);
    s.k = l.info[1];
    if (clamp01(dot(s.s.ns, s.l)) > 0.0f) {
      s.light = i;
      s.j = 0;
      s.res = 1.0f;
      s.ts = m_.shadow_start;
      return true;
    }
  }
  return false;
}

// Step 6: every hit's shadow marches, towards whichever light each is at.
void Worker::shadows(const std::vector<uint32_t>& hits) {
  if (job_.b.shadow_steps == 0) return;
  std::vector<uint32_t> active;
  for (uint32_t h : hits)
    if (next_shadow(samples_[h], 0)) active.push_back(h);
  V3 eye = v3(m_.eye);
  while (!active.empty()) {
    pts_.resize(active.size());
    for (size_t i = 0; i < active.size(); ++i) {
      const Sample& s = samples_[active[i]];
      pts_[i] = (eye + s.rd * s.ray.t) + s.l * s.ts;
    }
    eval_points(dist_, true);
    size_t keep = 0;
    for (size_t i = 0; i < active.size(); ++i) {
      Sample& s = samples_[active[i]];
      float d = out_[i];
      s.res = gmin(s.res, s.k * d / s.ts);
      s.ts += gmin(gmax(d, m_.shadow_min_step), m_.shadow_max_step);
      if (s.res >= 0.001f && s.ts <= s.tmax && ++s.j < job_.b.shadow_steps) {
        active[keep++] = active[i];
        continue;
      }
      s.s.sh[s.light] = clamp01(s.res);
      if (next_shadow(s, s.light + 1)) active[keep++] = active[i];
    }
    active.resize(keep);
  }
}

// sdf_sample after the march: the sample's colour in the view, linear.
V3 Worker::sample_colour(Sample& s, const Mat* mat) {
  const Ray& r = s.ray;
  s.bad = (r.cls & kPixelNonFinite) != 0;
  bool hit = (r.cls & kPixelHit) != 0;
  switch (job_.settings.view) {
    case View::Steps:
      if (r.cls & kPixelOvershoot) return {1.0f, 1.0f, 1.0f};
      return heat(static_cast<float>(r.steps) / static_cast<float>(std::max(1, job_.settings.march.max_steps)));
    case View::Depth: {
      float v = hit ? 1.0f - r.t / m_.far : 0.0f;
      return {v, v, v};
    }
    case View::Stats:
    case View::Shaded:
    case View::Normals:
    case View::Ao:
    case View::Shadow:
    case View::Material: break;
  }
  if (!hit) return job_.settings.view == View::Shaded ? sky(s.rd, m_) : V3{};
  V3 p = v3(m_.eye) + s.rd * r.t;
  float shadow;
  V3 col = shade(p, s.rd, r.t, s.s, *mat, m_, job_.settings.lighting.specular, job_.settings.lighting.fog, shadow);
  if (job_.settings.view == View::Normals) col = s.s.ns * 0.5f + V3{0.5f, 0.5f, 0.5f};
  if (job_.settings.view == View::Ao) col = V3{1, 1, 1} * exact_grey(s.s.ao);
  if (job_.settings.view == View::Shadow) col = V3{1, 1, 1} * exact_grey(shadow);
  if (job_.settings.view == View::Material) col = mat->albedo;
  s.bad = s.bad || not_finite(col.x) || not_finite(col.y) || not_finite(col.z);
  return col;
}

// Step 7 for every sample: materials of the hits in one eval, then colours.
void Worker::colours(const std::vector<uint32_t>& hits) {
  std::vector<Mat> mats(hits.size(), job_.base);
  if (!job_.mat.results.empty()) {
    size_t n = hits.size();
    x_.resize(n), y_.resize(n), z_.resize(n);
    for (size_t h = 0; h < n; ++h) {
      const Sample& s = samples_[hits[h]];
      V3 p = v3(m_.eye) + s.rd * s.ray.t;
      x_[h] = p.x, y_[h] = p.y, z_[h] = p.z;
    }
    std::vector<std::vector<float>> res(job_.mat.results.size(), std::vector<float>(n));
    std::vector<float*> outs;
    for (auto& v : res) outs.push_back(v.data());
    mat_.eval_all(x_.data(), y_.data(), z_.data(), n, outs.data());
    for (size_t h = 0; h < n; ++h)
      for (int c = 0; c < 5; ++c) {
        if (job_.slot[c] < 0) continue;
        float v = res[static_cast<size_t>(job_.slot[c])][h];
        if (c < 3) mats[h].albedo[c] = v;
        else (c == 3 ? mats[h].ks : mats[h].rough) = v;
      }
  }
  size_t next = 0;
  for (uint32_t i = 0; i < samples_.size(); ++i) {
    const Mat* mat = next < hits.size() && hits[next] == i ? &mats[next++] : &job_.base;
    samples_[i].col = sample_colour(samples_[i], mat);
  }
}

Mat Worker::material_of_first() {
  Mat mat = job_.base;
  if (job_.mat.results.empty()) return mat;
  V3 p = v3(m_.eye) + samples_[0].rd * samples_[0].ray.t;
  std::vector<float> res(job_.mat.results.size());
  std::vector<float*> outs;
  for (float& v : res) outs.push_back(&v);
  mat_.eval_all(&p.x, &p.y, &p.z, 1, outs.data());
  for (int c = 0; c < 5; ++c) {
    if (job_.slot[c] < 0) continue;
    float v = res[static_cast<size_t>(job_.slot[c])];
    if (c < 3) mat.albedo[c] = v;
    else (c == 3 ? mat.ks : mat.rough) = v;
  }
  return mat;
}

void Worker::surfaces() {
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

uint8_t unorm8(float v) { return static_cast<uint8_t>(clamp01(v) * 255.0f + 0.5f); }

// main() of march.glsl: the samples' average, gamma, the NaN colour, the
// legend of the steps view, the stats view's bytes.
void Worker::write(int x0, int y0, int w, int h, Image& img) {
  const RenderSettings& st = job_.settings;
  int n = job_.b.samples;
  float W = static_cast<float>(job_.width), H = static_cast<float>(job_.height);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* px = &img.rgba[(static_cast<size_t>(y0 + y) * static_cast<size_t>(job_.width) + static_cast<size_t>(x0 + x)) * 4];
      const Sample* s = &samples_[static_cast<size_t>((y * w + x) * n)];
      float fx = static_cast<float>(x0 + x) + 0.5f, fy = static_cast<float>(job_.height - 1 - (y0 + y)) + 0.5f;
      V3 col;
      bool bad = false;
      float hs = gmax(2.0f, std::floor(H / 16.0f));
      if (st.view == View::Steps && fy < hs) {
        col = legend(fx, fy, hs, W, std::max(1, st.march.max_steps));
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
        col = col / static_cast<float>(n);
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

void Worker::tile(int x0, int y0, Image& img, int tw, int th) {
  int w = std::min(tw, job_.width - x0), h = std::min(th, job_.height - y0);
  make_rays(x0, y0, w, h);
  march();
  surfaces();
  write(x0, y0, w, h, img);
}

// trace_pixel's helpers.
std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}
std::string vec(V3 v) { return fmt("(%.6g, %.6g, %.6g)", v.x, v.y, v.z); }

// The value of every IR node at one point (float, as the renderer sees it).
class NodeValues {
 public:
  explicit NodeValues(const Scene& s, const FrameInputs& frame) : s_(s) {
    std::vector<NodeId> all(s.ir.size());
    for (NodeId i = 0; i < all.size(); ++i) all[i] = i;
    tape_ = make_tape(s.ir, all);
    ev_ = std::make_unique<Evaluator<float>>(tape_);
    ev_->set_time(frame.time);
    for (size_t i = 0; i < frame.params.size(); ++i) ev_->set_param(i, frame.params[i]);
    values_.resize(all.size());
  }
  void at(V3 p) {
    std::vector<float*> outs;
    for (float& v : values_) outs.push_back(&v);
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
  std::unique_ptr<Evaluator<float>> ev_;
  std::vector<float> values_;
};

// The primary ray's steps, one line each.
std::string trace_steps(const Job& job, const Sample& first) {
  NodeValues nodes(job.scene, job.frame);
  Ray r;
  r.omega = job.m.relax;
  V3 eye = v3(job.m.eye);
  std::string out = "primary ray: eye " + vec(eye) + ", direction " + vec(first.rd) + "\n";
  for (bool go = true; go;) {
    V3 p = eye + first.rd * r.t;
    nodes.at(p);
    Evaluator<float> ev(job.dist);
    ev.set_time(job.frame.time);
    for (size_t i = 0; i < job.frame.params.size(); ++i) ev.set_param(i, job.frame.params[i]);
    float d = ev.eval_one(p.x, p.y, p.z);
    float t = r.t;
    go = march_step(r, d, job.m, std::max(1, job.settings.march.max_steps));
    std::string path;
    NodeId id = nodes.decider(path);
    out += fmt("  step %3.0f  t %-12.7g d %-13.7g", r.steps, t, d) + path + "decided by " + nodes.describe(id) + "\n";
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

}  // namespace

std::string trace_pixel(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame, int width,
                        int height, int x, int y) {
  if (x < 0 || y < 0 || x >= width || y >= height) return "pixel outside the image\n";
  RenderSettings st = settings;
  if (st.view == View::Stats) st.view = View::Shaded;
  Job job = make_job(scene, st, frame, width, height);
  Image img{width, height, std::vector<uint8_t>(static_cast<size_t>(width) * static_cast<size_t>(height) * 4)};
  Worker worker(job);
  worker.tile(x, y, img, 1, 1);
  const Sample& s = worker.first();
  std::string out = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") of " + std::to_string(width) + "x" +
                    std::to_string(height) + ", its first sample:\n" + trace_steps(job, s);
  if (s.ray.cls & kPixelHit) {
    V3 p = v3(job.m.eye) + s.rd * s.ray.t;
    Mat mat = worker.material_of_first();
    out += "hit point " + vec(p) + "\nnormal " + vec(s.s.n) + (job.b.bump ? ", bumped " + vec(s.s.ns) : "") + "\n";
    out += "material: albedo " + vec(mat.albedo) + fmt(", specular %.4g, roughness %.4g\n", mat.ks, mat.rough);
    out += fmt("ambient occlusion %.4f\n", s.s.ao) + (job.b.ao_samples ? "" : "(AO off)\n");
    Terms terms;
    float shadow;
    shade(p, s.rd, s.ray.t, s.s, mat, job.m, st.lighting.specular, st.lighting.fog, shadow, &terms);
    for (size_t i = 0; i < job.m.lights.size(); ++i) {
      const ShaderLight& l = job.m.lights[i];
      const char* kind = l.info[0] == 2.0f ? "sky" : l.info[0] == 1.0f ? "point" : "directional";
      out += "light " + std::to_string(i) + " (" + kind + "): " +
             (l.info[0] == 2.0f ? fmt("hemisphere term %.4f (times AO)\n", terms.dif[i])
                                : fmt("diffuse %.4f, shadow %.4f\n", terms.dif[i], s.s.sh[i]));
    }
    out += "diffuse light " + vec(terms.lin) + ", specular " + vec(terms.spe) + "\n";
    float fog = st.lighting.fog ? 1.0f - std::exp(-job.m.fog_density * s.ray.t * s.ray.t) : 0.0f;
    out += fmt("fog %.4f\n", fog);
  }
  const uint8_t* px = &img.rgba[(static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 4];
  out += fmt("final colour (%.0f, %.0f, %.0f)", px[0], px[1], px[2]) + " in the " + view_name(st.view) + " view";
  if (st.aa > 1) out += " (all " + std::to_string(st.aa * st.aa) + " samples)";
  return out + "\n";
}

std::optional<Image> render_cpu(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame,
                                const CpuOptions& opt) {
  CpuOptions o = opt;
  o.width = std::max(0, o.width), o.height = std::max(0, o.height);
  Job job = make_job(scene, settings, frame, o.width, o.height);
  Image img{o.width, o.height, std::vector<uint8_t>(static_cast<size_t>(o.width) * static_cast<size_t>(o.height) * 4)};
  int tiles_x = (o.width + kTile - 1) / kTile, tiles_y = (o.height + kTile - 1) / kTile;
  int tiles = tiles_x * tiles_y;
  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, tiles));
  std::atomic<int> next{0};
  std::atomic<bool> stopped{false};
  std::atomic<uint64_t> evals{0}, steps{0};
  if (o.cancel) o.cancel->armed.store(1);
  auto work = [&] {
    Worker worker(job);
    for (int t; (t = next.fetch_add(1)) < tiles;) {
      if (o.cancel && o.cancel->requested.load() != 0) {
        stopped = true;
        break;
      }
      worker.tile((t % tiles_x) * kTile, (t / tiles_x) * kTile, img);
    }
    evals += worker.evals;
    steps += worker.primary_steps;
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (o.cancel) o.cancel->armed.store(0);
  if (stopped) return std::nullopt;
  if (o.counters) *o.counters = {.field_evals = evals.load(), .primary_steps = steps.load()};
  return img;
}

}  // namespace sdf::render
