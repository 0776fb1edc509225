// sdfc_native_bench: the interpreter against the same field compiled natively.
//
// Part 1, one thread: examples/columns.sdf through the float interpreter on
// each build of its batch loop this CPU runs (portable, AVX2, AVX-512)
// against its hand-written twin (native_columns.h, this file built -O3
// -march=native; native_fast.cpp adds -fno-math-errno, which lets GCC
// vectorise sqrt), at the same random points in [-2, 2]^3, in interleaved
// runs; medians of the thread's CPU time, and the interpreter's speed as a
// share of native's (>= 1.0x is the target). The largest difference
// between the two fields is printed, to show they are the same field.
//
// Part 2, every core: `sdfc eval` of the same points as an f32 binary file
// with --threads 1, 2, 4... up to the cores, interleaved; medians of wall
// time (the whole command: start, compile, read, evaluate, write) and the
// speedup over one thread.
//
//   build/tests/sdfc_native_bench [--points N] [--runs R] [--eval-points M] [--eval-runs E]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "compile.h"
#include "interp.h"
#define SDFC_NATIVE_NS native
#include "native_columns.h"
#include "tape.h"

namespace sdf::native_fast {
void columns_at(const float* x, const float* y, const float* z, size_t n, float* out);
}

namespace {

using Clock = std::chrono::steady_clock;

double thread_cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct Soa {
  std::vector<float> x, y, z;
};

Soa random_points(size_t n) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> u(-2.f, 2.f);
  Soa p{std::vector<float>(n), std::vector<float>(n), std::vector<float>(n)};
  for (size_t i = 0; i < n; ++i) p.x[i] = u(rng), p.y[i] = u(rng), p.z[i] = u(rng);
  return p;
}

// One thread: native and each interpreter build, interleaved.
void race(const sdf::Tape& tape, const Soa& p, int runs) {
  size_t n = p.x.size();
  std::vector<sdf::Isa> isas;
  for (sdf::Isa isa : {sdf::Isa::Portable, sdf::Isa::Avx2, sdf::Isa::Avx512})
    if (sdf::isa_supported(isa)) isas.push_back(isa);
  std::vector<sdf::Evaluator<float>> evs;
  for (sdf::Isa isa : isas) evs.emplace_back(tape).set_isa(isa);
  std::vector<float> native(n), fast(n), interp(n);
  std::vector<double> t_native, t_fast;
  std::vector<std::vector<double>> t_interp(isas.size());
  for (int r = 0; r < runs; ++r) {
    double t0 = thread_cpu();
    sdf::native::columns(p.x.data(), p.y.data(), p.z.data(), n, native.data());
    t_native.push_back(thread_cpu() - t0);
    t0 = thread_cpu();
    sdf::native_fast::columns_at(p.x.data(), p.y.data(), p.z.data(), n, fast.data());
    t_fast.push_back(thread_cpu() - t0);
    for (size_t k = 0; k < isas.size(); ++k) {
      t0 = thread_cpu();
      evs[k].eval(p.x.data(), p.y.data(), p.z.data(), n, interp.data());
      t_interp[k].push_back(thread_cpu() - t0);
    }
  }
  double worst = 0;
  for (size_t i = 0; i < n; ++i)
    worst = std::max({worst, double(std::fabs(native[i] - interp[i])), double(std::fabs(fast[i] - interp[i]))});
  double tn = median(t_native), tf = median(t_fast);
  std::printf("one thread, %zu points, median of %d interleaved runs (CPU time)\n", n, runs);
  std::printf("  %-44s %8.2f ms  %7.1f M points/s\n", "native -O3 -march=native", 1e3 * tn, 1e-6 * double(n) / tn);
  std::printf("  %-44s %8.2f ms  %7.1f M points/s\n", "native -O3 -march=native -fno-math-errno", 1e3 * tf,
              1e-6 * double(n) / tf);
  for (size_t k = 0; k < isas.size(); ++k) {
    double t = median(t_interp[k]);
    std::printf("  interpreter %-32s %8.2f ms  %7.1f M points/s  %.2fx native's speed, %.2fx the -fno-math-errno one's%s\n",
                sdf::isa_name(isas[k]), 1e3 * t, 1e-6 * double(n) / t, tn / t, tf / t,
                isas[k] == sdf::default_isa() ? "  (default)" : "");
  }
  std::printf("  largest |native - interpreter| (both natives): %.3g\n", worst);
}

// The wall time of one command, and its CPU time (the children's).
bool timed(const std::string& cmd, double& wall, double& cpu) {
  rusage before, after;
  getrusage(RUSAGE_CHILDREN, &before);
  auto t0 = Clock::now();
  int status = std::system(cmd.c_str());
  wall = std::chrono::duration<double>(Clock::now() - t0).count();
  getrusage(RUSAGE_CHILDREN, &after);
  auto secs = [](const rusage& u) {
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  cpu = secs(after) - secs(before);
  return status == 0;
}

// Every core: sdfc eval --threads k on an f32 file of the points.
int scaling(const std::string& scene, const Soa& p, int runs) {
  size_t n = p.x.size();
  std::vector<float> xyz(3 * n);
  for (size_t i = 0; i < n; ++i) xyz[3 * i] = p.x[i], xyz[3 * i + 1] = p.y[i], xyz[3 * i + 2] = p.z[i];
  std::string file = std::filesystem::temp_directory_path() / ("sdfc_native_bench_" + std::to_string(getpid()) + ".f32");
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(xyz.data()), std::streamsize(xyz.size() * 4));
  unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<unsigned> counts;
  for (unsigned k = 1; k < cores; k *= 2) counts.push_back(k);
  counts.push_back(cores);
  std::vector<std::vector<double>> wall(counts.size()), cpu(counts.size());
  for (int r = 0; r < runs; ++r)
    for (size_t i = 0; i < counts.size(); ++i) {
      std::string cmd = std::string(SDFC_BINARY) + " eval " + scene + " --format f32 --points " + file + " --threads " +
                        std::to_string(counts[i]) + " -o /dev/null";
      double w, c;
      if (!timed(cmd, w, c)) return std::fprintf(stderr, "sdfc_native_bench: '%s' failed\n", cmd.c_str()), 1;
      wall[i].push_back(w), cpu[i].push_back(c);
    }
  std::filesystem::remove(file);
  std::printf("sdfc eval, %zu points as f32 binary, %u cores, median of %d interleaved runs\n", n, cores, runs);
  double w1 = median(wall[0]);
  for (size_t i = 0; i < counts.size(); ++i)
    std::printf("  --threads %-3u wall %8.1f ms  CPU %8.1f ms  speedup %.2fx over one thread\n", counts[i],
                1e3 * median(wall[i]), 1e3 * median(cpu[i]), w1 / median(wall[i]));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  size_t n = 1'000'000, eval_n = 1'000'000;
  int runs = 15, eval_runs = 7;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--points") n = std::stoul(argv[i + 1]);
    else if (a == "--runs") runs = std::stoi(argv[i + 1]);
    else if (a == "--eval-points") eval_n = std::stoul(argv[i + 1]);
    else if (a == "--eval-runs") eval_runs = std::stoi(argv[i + 1]);
    else return std::fprintf(stderr, "usage: sdfc_native_bench [--points N] [--runs R] [--eval-points M] [--eval-runs E]\n"), 2;
  }
  std::string scene = std::string(SDFC_SOURCE_DIR) + "/examples/columns.sdf";
  sdf::Compilation c = sdf::compile(scene, read_text(scene));
  if (!c.scene) return std::fprintf(stderr, "sdfc_native_bench: %s does not compile\n", scene.c_str()), 1;
  sdf::Tape tape = sdf::make_tape(c.scene->ir, c.scene->distance());
  std::printf("examples/columns.sdf: %zu instructions on the tape\n", tape.code.size());
  race(tape, random_points(n), runs);
  return scaling(scene, random_points(eval_n), eval_runs);
}
