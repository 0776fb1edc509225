// sdfc_scale_bench: how sdfc grows with the number of primitives in a scene.
// Generates unions of n primitives in two families and drives the built
// `sdfc` binary (SDFC_BINARY) on each, so it measures what users run:
//   - mixed: n random spheres, boxes and tori (fixed seed) of random sizes
//     and positions over a floor plane, written out one by one;
//   - loop: a `for` loop of n instances of one shape (a sphere) that differ
//     only in constants (position, radius), as instancing sees them (nested
//     loops above the checker's 1,024 trips per loop).
// Both keep the image alike at every n: the primitives fill the same box
// over the floor and shrink as n^(-1/3), under one fixed camera.
// Per n it reports:
//   - `sdfc glsl`: CPU seconds of the process (wait4), and the shader's bytes;
//     beside them the bytes of the shader `sdfc render` links (its --verbose
//     line: the scene about the render's origin);
//   - the GL cold compile: `sdfc render --verbose` of one frame at 320x180
//     with MESA_SHADER_CACHE_DISABLE=true, stopped at the frame's line
//     (before the report's stats view, a second program): the process CPU
//     seconds up to that line, less `sdfc glsl`'s seconds (the front end and
//     glslang, which render also runs) and less one frame: the driver's
//     compile + link + first draw, where llvmpipe JITs;
//   - the frame time on GL and on the CPU backend (`--backend cpu`): a
//     render of frames 0..K without --verbose (whose report would draw the
//     stats view after every frame; GL with Mesa's cache on: the compile is
//     not what is timed here), the median over frames 1..K of the process
//     CPU milliseconds between two progress lines (read with
//     clock_getcpuclockid on the running child: every thread, llvmpipe's and
//     the CPU renderer's included; the PNG's writing too), and the median
//     wall milliseconds beside it;
//   - primitive evaluations per pixel: map() evaluations per pixel of the
//     CPU renderer (its CpuCounters, one frame drawn in a forked child as
//     `sdfc render` draws it) times n (the floor not counted), times the share of the distance's
//     work not skipped where `sdfc render --backend cpu --verbose` (one
//     frame) reports a share skipped (a line with "skipped" and a
//     percentage; 0% skipped otherwise).
// Every measurement is a process killed after --max-seconds S of its CPU
// time (or 10 S of wall time), reported as "> S s" rather than waited for.
// The table is markdown for BENCHMARKS.md.
//
//   build/tests/sdfc_scale_bench [--family mixed|loop|all] [--sizes N,N,...] [--max-seconds S]
//                                [--frames K] [--keep DIR] [--sdfc PATH] [--backends gl,cpu]
//
// --keep DIR keeps the scenes, shaders and frames there; --sdfc runs another
// build of sdfc; --backends gl or cpu measures only that backend's columns.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "compile.h"
#include "cpu.h"
#include "frame.h"
#include "renderer.h"

namespace {

namespace fs = std::filesystem;

double now_s(clockid_t id) {
  timespec ts{};
  if (clock_gettime(id, &ts) != 0) return NAN;
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// ---- The scenes.

// The camera, the floor and the box the primitives fill, the same at every n.
const char* kHeader = "camera { eye = vec3(0, 5, 10); target = vec3(0, 0.5, 0); fov = 50 }\n";
const char* kFloor = "plane(vec3(0, 1, 0), 0)";

// A primitive's size at n: the box's volume share they fill stays alike.
double size_at(int n) { return 0.9 / std::cbrt(static_cast<double>(n)); }

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string mixed_scene(int n) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(0, 1);
  std::string s = std::string(kHeader) + "scene = union(" + kFloor;
  double k = size_at(n);
  for (int i = 0; i < n; ++i) {
    double r = k * (0.4 + 0.6 * u(rng));
    std::string at = "vec3(" + num(8 * u(rng) - 4) + ", " + num(r + 1.5 * u(rng)) + ", " + num(8 * u(rng) - 4) + ")";
    int kind = static_cast<int>(3 * u(rng));
    std::string shape = kind == 0   ? "sphere(" + num(r) + ")"
                        : kind == 1 ? "box(vec3(" + num(r * 0.8) + ", " + num(r * (0.5 + 0.5 * u(rng))) + ", " + num(r * 0.7) + "))"
                                    : "torus(" + num(r * 0.8) + ", " + num(r * 0.3) + ")";
    s += ",\n  translate(" + shape + ", " + at + ")";
  }
  return s + ")\n";
}

// One instance at index i (an expression of the loop variables): a sphere
// whose size and place are a low-discrepancy sequence of i (mod of i times
// irrational steps), folded by the checker. Kept to few operations: every
// folded constant is an IR node, and 10,000 instances must stay under the
// IR's 250,000 nodes.
std::string loop_instance(const std::string& i, int n) {
  std::string r = num(size_at(n)) + " * (0.4 + mod(" + i + " * 0.3819660113, 0.6))";
  return "{ let r = " + r + "\n    translate(sphere(r), vec3(mod(" + i + " * 6.0390213, 8) - 4, r + mod(" + i +
         " * 0.9250953, 1.5), mod(" + i + " * 4.5587223, 8) - 4)) }";
}

std::string loop_scene(int n) {
  std::string s = std::string(kHeader) + "scene = union(" + kFloor + ",\n  ";
  if (n <= 1000) return s + "union(for i in 0.." + std::to_string(n) + " " + loop_instance("i", n) + "))\n";
  int rows = (n + 999) / 1000, per = n / rows;  // n = rows * per for the sizes used here
  return s + "union(for j in 0.." + std::to_string(rows) + " { union(for k in 0.." + std::to_string(per) + " " +
         loop_instance("(j * " + std::to_string(per) + " + k)", n) + ") }))\n";
}

// ---- Running sdfc.

struct Run {
  bool finished = false;       // exited before the deadline (or stopped)
  bool stopped = false;        // killed at its first stamped line, as asked
  int status = 0;              // wait4's
  double cpu_s = 0;            // the child's user + system seconds (wait4)
  std::vector<double> line_cpu, line_wall;  // at each progress line: the child's CPU and wall seconds since the start
  std::string err;             // its stderr
};

// The sdfc binary run: the build's, or --sdfc PATH.
std::string g_sdfc = SDFC_BINARY;

// A child's limit: max_s seconds of its CPU time (all its threads), or
// kWallFactor times that of wall time (a child that waits on nothing) on a
// machine shared with other work.
constexpr double kWallFactor = 10;

struct Limit {
  clockid_t clk{};
  bool have_clock = false;
  double w0 = 0, max_s = 0;
  Limit(pid_t pid, double max) : have_clock(clock_getcpuclockid(pid, &clk) == 0), w0(now_s(CLOCK_MONOTONIC)), max_s(max) {}
  double cpu() const { return have_clock ? now_s(clk) : NAN; }
  double wall() const { return now_s(CLOCK_MONOTONIC) - w0; }
  bool passed() const { return cpu() > max_s || wall() > kWallFactor * max_s; }
};

// How to run sdfc: the lines to stamp, whether to stop at the first one,
// whether Mesa's shader cache is off.
struct Watch {
  std::string mark = " written (";  // the progress line of each frame of an animation
  bool stop_at_mark = false;         // SIGKILL at the first stamped line (its figures are all that is wanted)
  bool cold_gl = false;              // MESA_SHADER_CACHE_DISABLE=true
};

// Runs argv with stderr read line by line; each line holding watch.mark is
// stamped with the child's CPU and wall time. Killed (SIGKILL) past its
// Limit.
Run run(const std::vector<std::string>& argv, double max_s, const Watch& watch = {}) {
  int fds[2];
  if (pipe(fds) != 0) std::perror("pipe"), std::exit(1);
  pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 2);
    close(fds[0]), close(fds[1]);
    int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    if (watch.cold_gl) setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
    std::vector<char*> a;
    for (const std::string& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execv(a[0], a.data());
    _exit(127);
  }
  close(fds[1]);
  Limit limit(pid, max_s);
  Run r;
  std::string pending;
  char buf[4096];
  bool over = false;
  while (!(over = limit.passed())) {
    pollfd p{.fd = fds[0], .events = POLLIN, .revents = 0};
    if (poll(&p, 1, 200) <= 0) continue;
    ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;  // the child closed stderr: it is exiting
    double cpu = limit.cpu(), wall = limit.wall();
    pending.append(buf, static_cast<size_t>(n));
    for (size_t nl; (nl = pending.find('\n')) != std::string::npos; pending.erase(0, nl + 1)) {
      std::string line = pending.substr(0, nl);
      if (line.find(watch.mark) != std::string::npos) r.line_cpu.push_back(cpu), r.line_wall.push_back(wall);
      r.err += line + "\n";
    }
    if (watch.stop_at_mark && !r.line_cpu.empty()) break;
  }
  close(fds[0]);
  r.stopped = watch.stop_at_mark && !r.line_cpu.empty();
  if (r.stopped || over) kill(pid, SIGKILL);
  rusage ru{};
  // stderr closed: the child is exiting, or it closed its stderr and goes on.
  while (wait4(pid, &r.status, WNOHANG, &ru) == 0) {
    if (!over && (over = limit.passed())) kill(pid, SIGKILL);
    usleep(10000);
  }
  r.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  r.finished = r.stopped || (!over && WIFEXITED(r.status));
  return r;
}

bool ok(const Run& r) { return r.finished && (r.stopped || WEXITSTATUS(r.status) == 0); }

// The frames' CPU and wall milliseconds after the first (median), and the
// CPU seconds up to the first frame.
struct Frames {
  double first_cpu_s = NAN, cpu_ms = NAN, wall_ms = NAN;
  size_t timed = 0;  // frames after the first that were timed
};

Frames frames_of(const Run& r) {
  Frames f;
  if (r.line_cpu.empty()) return f;
  f.first_cpu_s = r.line_cpu[0];
  std::vector<double> c, w;
  for (size_t i = 1; i < r.line_cpu.size(); ++i) {
    c.push_back(1e3 * (r.line_cpu[i] - r.line_cpu[i - 1]));
    w.push_back(1e3 * (r.line_wall[i] - r.line_wall[i - 1]));
  }
  f.cpu_ms = median(c), f.wall_ms = median(w), f.timed = c.size();
  return f;
}

// The share of the distance's work skipped, as `render --verbose` states it
// on a line with "skipped" and a percentage; 0 where no line says so.
double skipped_share(const std::string& err) {
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);) {
    if (line.find("skipped") == std::string::npos) continue;
    size_t pct = line.find('%');
    if (pct == std::string::npos) continue;
    size_t b = pct;
    while (b > 0 && (std::isdigit(static_cast<unsigned char>(line[b - 1])) || line[b - 1] == '.')) --b;
    if (b < pct) return std::atof(line.substr(b, pct - b).c_str()) / 100;
  }
  return 0;
}

// map() evaluations per pixel of one CPU frame, drawn as `sdfc render`
// draws it (the scene's blocks, about the render's origin), in a forked
// child killed past its Limit; nullopt then.
std::optional<double> map_evals_per_pixel(const std::string& text, int w, int h, double max_s) {
  int fds[2];
  if (pipe(fds) != 0) return std::nullopt;
  pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    sdf::Compilation c = sdf::compile("scale.sdf", text);
    double per_px = -1;
    if (c.scene) {
      // The knobs' settings as they are: the camera is not framed.
      const sdf::render::FramePlan plan = sdf::render::plan_frame(*c.scene, {.width = w, .height = h, .frame_camera = false});
      sdf::render::CpuCounters counters;
      sdf::render::CpuRenderer(plan, {.counters = &counters}).draw(plan.first, plan.inputs(0));
      per_px = static_cast<double>(counters.field_evals) / (double(w) * double(h));
    }
    ssize_t n = write(fds[1], &per_px, sizeof per_px);
    _exit(n == sizeof per_px ? 0 : 1);
  }
  close(fds[1]);
  Limit limit(pid, max_s);
  double per_px = -1;
  bool got = false;
  for (pollfd p{.fd = fds[0], .events = POLLIN, .revents = 0}; !got && !limit.passed();)
    if (poll(&p, 1, 200) > 0) {
      got = read(fds[0], &per_px, sizeof per_px) == sizeof per_px;
      if (!got) break;  // the child died
    }
  if (!got) kill(pid, SIGKILL);
  close(fds[0]);
  waitpid(pid, nullptr, 0);
  if (!got || per_px < 0) return std::nullopt;
  return per_px;
}

// ---- One row.

struct Options {
  std::vector<std::string> families = {"mixed", "loop"};
  std::vector<int> sizes = {1, 10, 100, 1000, 10000};
  double max_s = 600;
  int frames = 5;  // timed frames after the first
  std::string keep;
  int w = 320, h = 180;
  bool gl = true, cpu = true;  // --backends
};

std::string over(double max_s) { return "> " + num(max_s) + " s"; }  // of CPU (or 10x that of wall time)

std::string fmt(double v, const char* f) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// `sdfc render` at o.w x o.h of `frames` frames, on GL or the CPU backend.
std::vector<std::string> render_args(const Options& o, const fs::path& scene, const fs::path& out, int frames, bool cpu,
                                     bool verbose) {
  std::vector<std::string> a = {g_sdfc.c_str(), "render", scene.string(), "--size", std::to_string(o.w) + "x" + std::to_string(o.h),
                                "--frames", std::to_string(frames), "--fps", "1", "--shader-budget", "0", "-o", out.string()};
  if (cpu) a.insert(a.end(), {"--backend", "cpu"});
  if (verbose) a.push_back("--verbose");
  return a;
}

// The bytes of the shaded program render linked, as its --verbose line
// says ("GL program 1 compiled and linked (shaded view, N bytes)"): the
// scene about the render's origin, what the driver compiles.
std::string linked_bytes(const std::string& err) {
  const std::string key = "compiled and linked (shaded view, ";
  size_t at = err.find(key);
  return at == std::string::npos ? "-" : std::to_string(std::atoll(err.c_str() + at + key.size()));
}

// A cell for a frame time: CPU ms (wall ms), or why there is none.
std::string frame_cell(const Frames& f, const Run& r, double max_s) {
  if (f.timed) return fmt(f.cpu_ms, "%.1f") + " (" + fmt(f.wall_ms, "%.1f") + ")";
  return r.finished ? "fails" : over(max_s);
}

void say_failure(const Run& r, const char* what, const fs::path& scene) {
  if (r.finished && !ok(r)) std::fprintf(stderr, "sdfc_scale_bench: %s of %s failed:\n%s", what, scene.c_str(), r.err.c_str());
}

// The cells of one row, "-" where not measured.
struct Cells {
  std::string glsl = "-", bytes = "-", drawn = "-", compile = "-", gl = "-", cpu = "-", evals = "-", skipped = "-", prims = "-";
};

// `sdfc glsl`: its CPU seconds (returned) and bytes.
double glsl_cells(const Options& o, const fs::path& scene, const fs::path& frag, Cells& c) {
  Run g = run({g_sdfc, "glsl", scene.string(), "--shader-budget", "0", "-o", frag.string()}, o.max_s);
  say_failure(g, "sdfc glsl", scene);
  c.glsl = ok(g) ? fmt(g.cpu_s, "%.2f") : g.finished ? "fails" : over(o.max_s);
  if (ok(g)) c.bytes = std::to_string(fs::file_size(frag));
  return ok(g) ? g.cpu_s : 0;
}

// The cold compile, from one frame with --verbose, its process stopped at
// the frame's line (before the report draws its stats view, a second
// program); then the frames, Mesa's cache on, so their run does not wait for
// the compile again.
void gl_cells(const Options& o, const fs::path& scene, const fs::path& dir, double glsl_s, Cells& c) {
  Run cold = run(render_args(o, scene, dir / "cold.png", 1, false, true), o.max_s,
                 {.mark = ": " + std::to_string(o.w) + "x" + std::to_string(o.h) + " at t = ", .stop_at_mark = true, .cold_gl = true});
  say_failure(cold, "the cold GL render", scene);
  Run gl = run(render_args(o, scene, dir / "gl_%d.png", o.frames + 1, false, false), o.max_s);
  say_failure(gl, "the GL render", scene);
  Frames f = frames_of(gl);
  double first = cold.line_cpu.empty() ? NAN : cold.line_cpu[0];
  c.compile = std::isfinite(first) ? fmt(first - glsl_s - 1e-3 * (f.timed ? f.cpu_ms : 0), "%.2f")
              : cold.finished      ? "fails"
                                   : over(o.max_s);
  c.drawn = linked_bytes(cold.err);
  c.gl = frame_cell(f, gl, o.max_s);
}

// The CPU backend's frames (no --verbose: its report would draw the stats
// view after every frame); the share skipped from one frame with --verbose;
// map() evaluations per pixel counted in a child.
void cpu_cells(const Options& o, const fs::path& scene, const fs::path& dir, const std::string& text, int n, Cells& c) {
  Run cpu = run(render_args(o, scene, dir / "cpu_%d.png", o.frames + 1, true, false), o.max_s);
  say_failure(cpu, "the CPU render", scene);
  c.cpu = frame_cell(frames_of(cpu), cpu, o.max_s);
  Run said = run(render_args(o, scene, dir / "cpu_said.png", 1, true, true), o.max_s);
  double skipped = skipped_share(said.err);
  c.skipped = ok(said) ? fmt(100 * skipped, "%.1f%%") : over(o.max_s);
  std::optional<double> evals = map_evals_per_pixel(text, o.w, o.h, o.max_s);
  c.evals = evals ? fmt(*evals, "%.1f") : over(o.max_s);
  if (evals && ok(said)) c.prims = fmt(*evals * n * (1 - skipped), "%.0f");
}

void row(const Options& o, const std::string& family, int n, const fs::path& dir) {
  std::string text = family == "mixed" ? mixed_scene(n) : loop_scene(n);
  std::string stem = family + "_" + std::to_string(n);
  fs::path scene = dir / (stem + ".sdf");
  std::ofstream(scene) << text;
  Cells c;
  double glsl_s = glsl_cells(o, scene, dir / (stem + ".frag"), c);
  if (o.gl) gl_cells(o, scene, dir, glsl_s, c);
  if (o.cpu) cpu_cells(o, scene, dir, text, n, c);
  std::printf("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", family.c_str(), n, c.glsl.c_str(), c.bytes.c_str(),
              c.drawn.c_str(), c.compile.c_str(), c.gl.c_str(), c.cpu.c_str(), c.evals.c_str(), c.skipped.c_str(),
              c.prims.c_str());
  std::fflush(stdout);
}

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> v;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, ',');) v.push_back(std::max(1, std::atoi(part.c_str())));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    bool more = i + 1 < argc;
    if (a == "--family" && more) {
      std::string f = argv[++i];
      o.families = f == "all" ? std::vector<std::string>{"mixed", "loop"} : std::vector<std::string>{f};
    } else if (a == "--sizes" && more) o.sizes = parse_sizes(argv[++i]);
    else if (a == "--max-seconds" && more) o.max_s = std::max(1.0, std::atof(argv[++i]));
    else if (a == "--frames" && more) o.frames = std::max(1, std::atoi(argv[++i]));
    else if (a == "--keep" && more) o.keep = argv[++i];
    else if (a == "--sdfc" && more) g_sdfc = argv[++i];
    else if (a == "--backends" && more) {
      std::string b = argv[++i];
      o.gl = b.find("gl") != std::string::npos, o.cpu = b.find("cpu") != std::string::npos;
    }
    else {
      std::fprintf(stderr, "usage: sdfc_scale_bench [--family mixed|loop|all] [--sizes N,N,...] [--max-seconds S] [--frames K] [--keep DIR] [--sdfc PATH] [--backends gl,cpu]\n");
      return 2;
    }
  }
  for (const std::string& f : o.families)
    if (f != "mixed" && f != "loop") return std::fprintf(stderr, "sdfc_scale_bench: --family must be mixed, loop or all\n"), 2;
  std::string tmpl = (fs::temp_directory_path() / "sdfc_scale_XXXXXX").string();
  fs::path dir = o.keep.empty() ? fs::path(mkdtemp(tmpl.data())) : fs::path(o.keep);
  fs::create_directories(dir);
  std::printf("sdfc_scale_bench: %s; %dx%d; frames: medians of %d after the first; MESA_SHADER_CACHE_DISABLE=true on GL; "
              "each run killed after %s s of CPU (or %g times that of wall time)\n\n",
              g_sdfc.c_str(), o.w, o.h, o.frames, num(o.max_s).c_str(), kWallFactor);
  std::printf("| family | n | `sdfc glsl` CPU s | its bytes | render's shader bytes | GL cold compile CPU s | GL frame CPU ms (wall) | "
              "CPU-backend frame CPU ms (wall) | map() evals / pixel | skipped | primitive evals / pixel |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::fflush(stdout);
  for (const std::string& f : o.families)
    for (int n : o.sizes) row(o, f, n, dir);
  if (o.keep.empty()) fs::remove_all(dir);
  return 0;
}
