// sdfc_bench: CPU interpreter throughput on every example.
//
// For each example: points per second of the tape interpreter over a million
// random points in [-2, 2]^3 (float and double; median of --runs), and the
// wall time of the whole `sdfc eval --points FILE` command on a file of those
// points (parse, compile, evaluate, print; median of --cli-runs). One thread.
//
//   build/tests/sdfc_bench [--points N] [--runs R] [--cli-runs C] [EXAMPLE...]
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "compile.h"
#include "interp.h"
#include "tape.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class T>
double eval_rate(const sdf::Scene& s, const sdf::Tape& tape, const std::vector<double>& xyz, int runs) {
  size_t n = xyz.size() / 3;
  std::vector<T> x(n), y(n), z(n), out(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = static_cast<T>(xyz[3 * i]);
    y[i] = static_cast<T>(xyz[3 * i + 1]);
    z[i] = static_cast<T>(xyz[3 * i + 2]);
  }
  sdf::Evaluator<T> ev(tape);
  ev.set_params(s.param_defaults());
  std::vector<double> times;
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    ev.eval(x.data(), y.data(), z.data(), n, out.data());
    times.push_back(seconds_since(t0));
  }
  volatile T sink = out[n / 2];
  (void)sink;
  return static_cast<double>(n) / median(times);
}

double cli_seconds(const std::string& scene, const std::string& points, bool dbl, int runs) {
  std::string cmd = std::string(SDFC_BINARY) + " eval " + scene + (dbl ? " --double" : "") + " --points " + points +
                    " > /dev/null";
  std::vector<double> times;
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    int status = std::system(cmd.c_str());
    times.push_back(seconds_since(t0));
    if (status != 0) {
      std::fprintf(stderr, "sdfc_bench: '%s' failed\n", cmd.c_str());
      std::exit(1);
    }
  }
  return median(times);
}

}  // namespace

int main(int argc, char** argv) {
  size_t n = 1000000;
  int runs = 5, cli_runs = 3;
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--points" && i + 1 < argc) n = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--runs" && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (a == "--cli-runs" && i + 1 < argc) cli_runs = std::atoi(argv[++i]);
    else names.push_back(a);
  }
  namespace fs = std::filesystem;
  fs::path dir = fs::path(SDFC_SOURCE_DIR) / "examples";
  if (names.empty())
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".sdf") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());

  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-2, 2);
  std::vector<double> xyz(3 * n);
  for (double& v : xyz) v = u(rng);
  fs::path points = fs::temp_directory_path() / "sdfc_bench_points.txt";
  {
    std::ofstream f(points);
    char line[96];
    for (size_t i = 0; i < n; ++i) {
      std::snprintf(line, sizeof line, "%.6f %.6f %.6f\n", xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      f << line;
    }
  }

  std::printf("sdfc_bench: %zu points in [-2, 2]^3, median of %d (interpreter) and %d (CLI) runs, one thread\n\n", n,
              runs, cli_runs);
  std::printf("| example | tape instrs | float Mpts/s | double Mpts/s | `sdfc eval --points` float s | double s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : names) {
    fs::path path = dir / (name + ".sdf");
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    sdf::Compilation c = sdf::compile(path.filename().string(), ss.str());
    if (!c.scene) {
      std::fprintf(stderr, "sdfc_bench: %s does not compile\n", path.c_str());
      return 1;
    }
    sdf::Tape tape = sdf::make_tape(c.scene->ir, c.scene->distance());
    double rf = eval_rate<float>(*c.scene, tape, xyz, runs);
    double rd = eval_rate<double>(*c.scene, tape, xyz, runs);
    double cf = cli_seconds(path.string(), points.string(), false, cli_runs);
    double cd = cli_seconds(path.string(), points.string(), true, cli_runs);
    std::printf("| %s | %zu | %.1f | %.1f | %.3f | %.3f |\n", name.c_str(), tape.code.size(), rf / 1e6, rd / 1e6, cf, cd);
    std::fflush(stdout);
  }
  fs::remove(points);
  return 0;
}
