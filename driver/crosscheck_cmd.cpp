// sdfc crosscheck: the scene's distance near its surface (and at the points
// given) by the GPU shader, the float and the double interpreters, compared
// (crosscheck.h). The report goes to stdout; the op that amplified the worst
// point's error and the ops outside their GPU domain are located notes on
// stderr, as the compiler's diagnostics are. Exit 0 when every difference is
// within the tolerance, 1 otherwise.
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.h"
#include "crosscheck.h"
#include "gl_draw.h"
#include "host_uniforms.h"
#include "render_cmd.h"
#include "shader.h"

namespace sdf::driver {
namespace {

struct CrosscheckArgs {
  EvalArgs points;
  size_t samples = 1000;
  bool samples_given = false, verbose = false;
  double half = 0;
  std::string backend = "auto";
  size_t shader_budget = kHardInlinedLines;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string point_text(const Point& p) {
  return "(" + fmt("%.9g", p[0]) + ", " + fmt("%.9g", p[1]) + ", " + fmt("%.9g", p[2]) + ")";
}

}  // namespace

std::optional<std::vector<float>> gpu_distances(const Compilation& c, const Scene& s, const GpuProbeOptions& o,
                                                const FrameInputs& frame, const std::vector<Point>& pts, int& rc) {
  GlslShader frag = emit_fragment(s, gl::probe_main(false), {.scene_name = o.scene_name});
  std::string vert = emit_vertex();
  rc = kInputError;
  if (!within_budget(s, frag, o.shader_budget, ShaderUse::Compiled)) return std::nullopt;
  rc = kInternal;
  if (!validated(frag.source, ShaderStage::Fragment) || !validated(vert, ShaderStage::Vertex)) return std::nullopt;
  rc = kNoGl;
  auto ctx = open_gl(o.backend, o.verbose);
  if (!ctx) return std::nullopt;
  std::vector<float> xyz;
  for (const Point& p : pts) xyz.insert(xyz.end(), {float(p[0]), float(p[1]), float(p[2])});
  std::string log;
  std::vector<UniformValue> host = host_uniforms(frag.interface, s, frame);
  auto d = gl::probe(*ctx, vert, {frag.source, frag.interface, host}, xyz, 1, log);
  rc = kInternal;
  if (!d) report_driver_log(c, s, frag, log);
  return d;
}

namespace {

std::string pair_line(const CrossReport& r, const PairWorst& w) {
  const Point& p = r.points[w.index];
  const PointValues& v = r.values[w.index];
  std::string line = std::string(w.name) + ": worst " + fmt("%.3g", w.diff) + " (" + fmt("%.3g", w.ulps) +
                     " float ULPs of the reference; tolerance " + fmt("%.3g", w.tolerance) + ") at " + point_text(p) +
                     ": double " + fmt("%.17g", v.ref) + ", float " + fmt("%.9g", v.flt);
  if (r.has_gpu) line += ", gpu " + fmt("%.9g", v.gpu);
  return line + "; " + std::to_string(w.over) + " of " + std::to_string(r.points.size()) + " points over\n";
}

std::string bound_lines(const CrossReport& r) {
  const PointValues& v = r.values[r.worst().index];
  std::string out = "forward error bound of the float evaluation (each op's rounding carried through the IR to the "
                    "distance, first order in its operands' errors: tests/oracle/error_bound.h): ";
  out += std::isfinite(v.bound) ? fmt("%.3g", v.bound) : std::string("none");
  out += " at the worst point (measured " + fmt("%.3g", std::fabs(v.flt - v.ref)) + "); at most " +
         fmt("%.3g", r.max_bound) + " over the " + std::to_string(r.points.size() - r.unbounded) + " points with one\n";
  if (r.unbounded)
    out += "  no bound at " + std::to_string(r.unbounded) +
           " points (a NaN, or a jump the operands' error can cross): there only the measured difference stands\n";
  if (r.beyond_bound)
    out += "  the float evaluation is beyond its bound at " + std::to_string(r.beyond_bound) +
           " points: the bound's analysis is wrong there (please report it)\n";
  if (r.has_gpu) out += "  the GPU has no bound of its own: its figures above are measured differences only\n";
  return out;
}

std::string verdict(const CrossReport& r) {
  if (r.passed()) return "passed: every difference within the tolerance\n";
  std::string out = "FAILED:";
  for (const PairWorst& w : r.pairs)
    if (w.over) out += " " + std::string(w.name) + " over the tolerance at " + std::to_string(w.over) + " points;";
  out.back() = '\n';
  return out;
}

std::string report_text(const CrossReport& r, size_t sampled, double time) {
  std::string out = "sdfc crosscheck: " + std::to_string(r.points.size()) + " points";
  if (sampled) out += " (" + std::to_string(sampled) + " pulled onto the surface, each beside its start and a hair either side)";
  out += ", t = " + number_text(time) + "\n";
  out += "each backend evaluates at the same points (the floats nearest those given); the reference is the double interpreter\n";
  out += "tolerance: |a - b| <= max(" + number_text(kCrossAbs) + ", " + number_text(kCrossUlps) +
         " float ULPs of the largest of |reference|, |x|, |y|, |z|)\n";
  if (!r.has_gpu) out += "no GPU (--backend cpu): the float interpreter against the double one\n";
  for (const PairWorst& w : r.pairs) out += pair_line(r, w);
  out += bound_lines(r);
  if (r.amplifier) {
    out += "amplifier: at the worst point the float's relative error jumps x" + fmt("%.3g", r.jump) + " at one op (note on stderr)\n";
  } else {
    out += "amplifier: no op on the worst point's error path multiplies the float's relative error by " +
           number_text(kJump) + " or more\n";
  }
  if (r.worst_pair != 0 && !r.path.empty() && r.path.back().rel <= std::ldexp(1.0, -20))
    out += "  the float interpreter agrees with double at the worst point: its difference is the GPU's own (its ops' "
           "tolerances in ops.def, or the driver regrouping sums and products), which the walk does not see\n";
  out += "ops outside their GPU domain: " + (r.misses.empty() ? std::string("none") : std::to_string(r.misses.size()) + " (notes on stderr)") + "\n";
  return out + verdict(r);
}

// The span of the path's step i, or of the nearest step above it with one.
Span step_span(const Scene& s, const CrossReport& r, size_t i) {
  for (; i < r.path.size(); ++i) {
    NodeId n = r.path[i].node;
    if (n < s.node_span.size() && s.node_span[n].end > s.node_span[n].begin) return s.node_span[n];
  }
  return s.roots[0].span;
}

void say(const Compilation& c, const Diagnostic& d) {
  std::fputs(render_diagnostic(*c.source, d, colour_stderr()).c_str(), stderr);
}

}  // namespace

void note_amplifier(const Compilation& c, const Scene& s, const CrossReport& r) {
  size_t i = *r.amplifier;
  const PathStep& at = r.path[i];
  double before = i ? r.path[i - 1].rel : 0;
  Diagnostic d{.id = DiagId::N0070, .span = step_span(s, r, i),
               .message = "the float evaluation's relative error jumps from " + fmt("%.3g", before) + " to " +
                          fmt("%.3g", at.rel) + " (x" + fmt("%.3g", r.jump) + ") at this " +
                          op_info(s.ir.node(at.node).op).name + ", at " + point_text(r.points[r.worst().index]) +
                          ": double " + fmt("%.17g", at.ref) + ", float " + fmt("%.9g", at.flt)};
  d.help = "this op amplifies the rounding of its operands (a cancellation, or a large argument); compute it from "
           "smaller or exact terms";
  say(c, d);
}

namespace {

void note_misses(const Compilation& c, const CrossReport& r) {
  const Scene& s = *c.scene;
  for (const DomainMiss& m : r.misses) {
    const Node& n = s.ir.node(m.node);
    int arity = op_info(n.op).arity;
    std::string ops = fmt("%.9g", m.operands[0]);
    for (int k = 1; k < arity; ++k) ops += ", " + fmt("%.9g", m.operands[size_t(k)]);
    say(c, {.id = DiagId::N0071, .span = m.span,
            .message = std::string(op_info(n.op).name) + " is evaluated outside its GPU domain (ops.def) at " +
                       std::to_string(m.count) + " of " + std::to_string(r.points.size()) + " points, first at " +
                       point_text(m.at) + " with operands (" + ops + "): GLSL leaves it undefined there or the " +
                       "shader's tolerance does not hold"});
  }
}

// The path from where the worst error is born up to the distance, one node a
// line (--verbose).
std::string path_text(const CrossReport& r) {
  std::string out = "the worst point's error path, bottom up (node: double, float, relative error):\n";
  for (const PathStep& p : r.path)
    out += "  %" + std::to_string(p.node) + ": " + fmt("%.17g", p.ref) + ", " + fmt("%.9g", p.flt) + ", " +
           fmt("%.3g", p.rel) + "\n";
  return out;
}

int cmd_crosscheck(const CrosscheckArgs& a) {
  if (!a.points.at.empty() && !a.points.points.empty()) throw UsageError{"give --at X,Y,Z... or --points FILE, not both"};
  if (a.points.points == "-" && a.points.scene == "-") throw UsageError{"the scene and the points cannot both come from standard input"};
  if (a.samples > 1000000) throw UsageError{"--samples must be at most 1000000"};
  if (a.half > 1e30) throw UsageError{"--half must be above 0 and at most 1e30"};
  check_time(a.points.time);
  bool cpu = a.backend == "cpu";
  if (!cpu) parse_backend(a.backend);
  auto c = load(a.points.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  FrameInputs frame{.time = a.points.time, .params = param_values(s, a.points.sets)};
  std::vector<Point> pts;
  if (!a.points.at.empty() || !a.points.points.empty()) {
    auto given = gather_points<double>(a.points);
    if (!given) return kInputError;
    for (size_t i = 0; i < given->size(); ++i) pts.push_back({given->x[i], given->y[i], given->z[i]});
  }
  size_t sampled = pts.empty() || a.samples_given ? a.samples : 0;
  if (sampled) {
    std::vector<Point> near = surface_points(s, frame, render::audit_bounds(s, frame, a.half), sampled);
    pts.insert(pts.end(), near.begin(), near.end());
  }
  if (pts.empty()) throw UsageError{"no points to check: --samples 0 needs --at or --points"};
  std::optional<std::vector<float>> gpu;
  if (!cpu) {
    int rc = kOk;
    for (Point& p : pts) p = {double(float(p[0])), double(float(p[1])), double(float(p[2]))};
    GpuProbeOptions probe{.backend = parse_backend(a.backend), .verbose = a.verbose, .shader_budget = a.shader_budget,
                          .scene_name = base_name(a.points.scene)};
    if (!(gpu = gpu_distances(*c, s, probe, frame, pts, rc))) return rc;
  }
  CrossReport r = crosscheck(s, frame, std::move(pts), gpu ? &*gpu : nullptr);
  std::string out = report_text(r, sampled, a.points.time);
  if (a.verbose) out += path_text(r);
  if (!write_output("-", out)) return kInputError;
  if (r.amplifier && !r.passed()) note_amplifier(*c, s, r);
  note_misses(*c, r);
  return r.passed() ? kOk : kInputError;
}

}  // namespace

Command add_crosscheck_command(CLI::App& app) {
  auto a = std::make_shared<CrosscheckArgs>();
  CrosscheckArgs& ca = *a;
  auto* cmd = app.add_subcommand("crosscheck", "Compare the GPU shader, the float and the double interpreters near the surface and name the op that amplified the worst difference");
  cmd->add_option("SCENE", ca.points.scene, "the .sdf file ('-' for standard input)")->required();
  cmd->add_option("--time", ca.points.time, "the time t")->transform(number_flag())->capture_default_str();
  cmd->add_option("--set", ca.points.sets, "set a param: NAME=VALUE (repeatable)");
  cmd->add_option("--at", ca.points.at, "check these points X,Y,Z too (one or more; then no samples unless --samples)")->expected(1, -1);
  cmd->add_option("--points", ca.points.points, "check the points of this file too, three numbers per line ('-' for standard input; then no samples unless --samples)");
  cmd->add_option("--samples", ca.samples, "points pulled onto the surface (each checked with its start and a hair either side)")
      ->transform(count_flag())
      ->capture_default_str()
      ->each([&ca](const std::string&) { ca.samples_given = true; });
  cmd->add_option("--half", ca.half, "sample the cube [-H, H]^3 (default: the scene's finite part, widened by a quarter)")
      ->transform(number_flag(true));
  cmd->add_option("--backend", ca.backend, "auto, egl-device, egl-surfaceless, osmesa, or cpu (no GPU: float against double)")->capture_default_str();
  cmd->add_flag("-v,--verbose", ca.verbose, "say which GL backend was used and print the worst point's error path");
  add_shader_budget(cmd, ca.shader_budget);
  add_import_flag(cmd);
  return {cmd, [a] { return cmd_crosscheck(*a); }};
}

}  // namespace sdf::driver
