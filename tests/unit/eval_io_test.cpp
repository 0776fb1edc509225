// `sdfc eval` streaming its points (driver/points.h and the eval
// command): binary formats in and out, npy read and written, bounded memory
// for an input far larger than the cap, the same output on any number of
// threads and across chunk boundaries, located errors for bad binary input.
// The npy files are written and read back here by hand, from numpy's format
// description, not by sdfc's own code.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"

namespace sdf::test {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("sdfc_evalio_" + std::to_string(::getpid()) + "_" + name);
}
std::string temp_file(const std::string& name, const std::string& bytes) {
  std::string p = temp_path(name);
  write_file(p, bytes);
  return p;
}
std::string example(const std::string& name) { return source_dir() + "/examples/" + name; }

template <class T>
std::string raw(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
template <class T>
std::vector<T> values(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

// numpy's format 1.0: magic, version, header length, a dict padded with
// spaces to a multiple of 64 bytes and ended by '\n'.
std::string npy(const std::string& dict, const std::string& data) {
  std::string d = dict;
  d.append((64 - (10 + d.size() + 1) % 64) % 64, ' ');
  d += '\n';
  std::string h = std::string("\x93NUMPY\x01\x00", 8);
  h += static_cast<char>(d.size() & 0xFF);
  h += static_cast<char>(d.size() >> 8);
  return h + d + data;
}
std::string npy_dict(const std::string& descr, const std::string& shape, bool fortran = false) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
}

// An npy file read back: its dict and its data.
struct NpyRead {
  std::string dict, data;
};
NpyRead read_npy(const std::string& bytes) {
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  size_t len = static_cast<unsigned char>(bytes[8]) | static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8;
  EXPECT_EQ((10 + len) % 64, 0u);
  return {bytes.substr(10, len), bytes.substr(10 + len)};
}

std::vector<float> random_points(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-4.f, 4.f);
  std::vector<float> p(3 * n);
  for (float& v : p) v = u(rng);
  return p;
}

// The float interpreter at the points (interleaved x, y, z), in this process.
std::vector<float> interpreted(const std::string& scene_path, const std::vector<float>& p) {
  Compilation c = compile_ok(read_file(scene_path), scene_path);
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<float> ev(tape);
  ev.set_params(c.scene->param_defaults());
  size_t n = p.size() / 3;
  std::vector<float> x(n), y(n), z(n), d(n);
  for (size_t i = 0; i < n; ++i) x[i] = p[3 * i], y[i] = p[3 * i + 1], z[i] = p[3 * i + 2];
  ev.eval(x.data(), y.data(), z.data(), n, d.data());
  return d;
}

std::string as_text(const std::vector<float>& p) {
  std::string t;
  char buf[64];
  for (size_t i = 0; i < p.size(); i += 3) {
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g\n", double(p[i]), double(p[i + 1]), double(p[i + 2]));
    t += buf;
  }
  return t;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, 4) == 0 || (a != a && b != b); }

// 10 million points (120 MB of f32) under a 512 MB address-space cap: the
// reader streams. The values equal the interpreter's in this process, and on
// a slice the text path's. Under ASan (no ulimit, see test_util.h) 1 million.
TEST(EvalIo, TenMillionBinaryPointsInBoundedMemory) {
  size_t n = kSanitized ? 1'000'000 : 10'000'000;
  std::string scene = example("columns.sdf");
  std::vector<float> p = random_points(n, 7);
  std::string in = temp_file("ten.f32", raw(p)), out_path = temp_path("ten.out");
  std::string cap = kSanitized ? "" : "ulimit -v 524288;";
  std::string err;
  ASSERT_EQ(run_sdfc("eval " + scene + " --format f32 --points " + in + " -o " + out_path, nullptr, &err, cap), 0) << err;
  std::vector<float> got = values<float>(read_file(out_path));
  ASSERT_EQ(got.size(), n);
  std::vector<float> want = interpreted(scene, p);
  size_t differ = 0;
  for (size_t i = 0; i < n; ++i) differ += !same_bits(got[i], want[i]);
  EXPECT_EQ(differ, 0u);
  std::vector<float> slice(p.end() - 3 * 20000, p.end());
  std::string text;
  ASSERT_EQ(run_sdfc("eval " + scene + " --points " + temp_file("slice.txt", as_text(slice)), &text), 0);
  size_t i = n - 20000, pos = 0, bad = 0;
  for (; pos < text.size(); ++i) {
    size_t end = text.find('\n', pos);
    bad += !same_bits(std::strtof(text.c_str() + pos, nullptr), got[i]);
    pos = end + 1;
  }
  EXPECT_EQ(i, n);
  EXPECT_EQ(bad, 0u);
  fs::remove(in), fs::remove(out_path);
}

// The text output is what format_distance gave before streaming (%.9g, one
// line a point), whatever the threads and wherever the 4 MiB chunks end.
TEST(EvalIo, TextOutputIsTheSameOnAnyThreadsAndAcrossChunks) {
  std::string scene = example("arms.sdf");
  std::vector<float> p = random_points(300'000, 3);  // about 9 MB of text: three chunks
  std::string pts = temp_file("many.txt", "\xEF\xBB\xBF# points\n" + as_text(p));
  std::vector<float> want = interpreted(scene, p);
  std::string expect;
  char buf[32];
  for (float v : want) {
    if (v != v) expect += "nan\n";
    else expect += std::string(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9).ptr) + "\n";
  }
  for (const char* threads : {"1", "2", "7"}) {
    std::string out;
    ASSERT_EQ(run_sdfc("eval " + scene + " --threads " + threads + " --points " + pts, &out), 0);
    EXPECT_TRUE(out == expect) << "threads " << threads << ": " << out.size() << " bytes against " << expect.size();
  }
  std::string f32;
  ASSERT_EQ(run_sdfc("eval " + scene + " --output-format f32 --points " + pts, &f32), 0);
  EXPECT_EQ(f32, raw(want));
}

// An error in a late chunk names its line in the whole file, and the chunk
// with it writes nothing.
TEST(EvalIo, ErrorLinesCountAcrossChunks) {
  std::string text = as_text(random_points(400'000, 5));
  size_t at = 0;
  for (int line = 1; line < 350'000; ++line) at = text.find('\n', at) + 1;
  text.insert(at, "1 2 x\n");
  std::string pts = temp_file("late.txt", text), err, out;
  EXPECT_EQ(run_sdfc("eval " + example("arms.sdf") + " --points " + pts, &out, &err), 1);
  EXPECT_NE(err.find(pts + ":350000:5: error: 'x' is not a number"), std::string::npos) << err;
  EXPECT_LT(std::count(out.begin(), out.end(), '\n'), 350'000);
}

TEST(EvalIo, NpyRoundTrip) {
  std::string scene = example("columns.sdf");
  std::vector<float> p = random_points(5000, 11);
  std::vector<double> pd(p.begin(), p.end());
  std::vector<float> want = interpreted(scene, p);
  for (bool f8 : {false, true}) {
    std::string in = temp_file(f8 ? "in8.npy" : "in4.npy",
                               npy(npy_dict(f8 ? "<f8" : "<f4", "(5000, 3)"), f8 ? raw(pd) : raw(p)));
    std::string out = temp_path("out.npy"), err;
    ASSERT_EQ(run_sdfc("eval " + scene + " --points " + in + " -o " + out, nullptr, &err), 0) << err;
    NpyRead r = read_npy(read_file(out));
    EXPECT_EQ(r.dict.substr(0, r.dict.find('}') + 1), "{'descr': '<f4', 'fortran_order': False, 'shape': (5000,), }");
    EXPECT_EQ(r.data, raw(want)) << f8;
    // Detected by its magic on standard input too; --double writes '<f8'.
    std::string bytes;
    ASSERT_EQ(run_sdfc("eval " + scene + " --double --output-format npy --points - < " + in, &bytes), 0);
    NpyRead rd = read_npy(bytes);
    EXPECT_NE(rd.dict.find("'descr': '<f8'"), std::string::npos) << rd.dict;
    std::vector<double> d = values<double>(rd.data);
    ASSERT_EQ(d.size(), 5000u);
    for (size_t i = 0; i < d.size(); ++i) ASSERT_NEAR(d[i], want[i], 1e-4 * (1 + std::fabs(d[i]))) << i;
  }
  // f64 raw in, f64 raw out: the float evaluation widened exactly.
  std::string out;
  ASSERT_EQ(run_sdfc("eval " + scene + " --format f64 --points " + temp_file("in.f64", raw(pd)), &out), 0);
  EXPECT_EQ(out, raw(std::vector<double>(want.begin(), want.end())));
}

// Bad binary input: exit 1, the byte offset, never a crash, and the output
// file left as it was.
TEST(EvalIo, BadBinaryInputIsALocatedError) {
  std::string scene = example("arms.sdf");
  std::string pts3 = raw(random_points(3, 1)), data = raw(random_points(4, 2));
  std::vector<double> big = {1, 2, 3, 4, 1e39, 6};
  struct Case { std::string name, flags, bytes, want; };
  for (const Case& k : {
           Case{"cut.f32", "--format f32", pts3 + "abcde", "at byte 36: the input ends 5 bytes into a point (a point is 12 bytes"},
           Case{"cut.f64", "--format f64", std::string(30, '\0'), "at byte 24: the input ends 6 bytes into a point (a point is 24 bytes"},
           Case{"big.f64", "--format f64", raw(big), "at byte 32: '1e+39' is beyond the range of a float"},
           Case{"magic.npy", "", "NUMPYX plain text\n", "at byte 0: not an npy file"},
           Case{"short.npy", "", std::string("\x93NUMPY\x01", 7), "at byte 7: the input ends inside the npy header"},
           Case{"version.npy", "", std::string("\x93NUMPY\x09\x00\x10\x00", 10) + std::string(16, ' '), "at byte 6: npy format version 9"},
           Case{"be.npy", "", npy(npy_dict(">f4", "(4, 3)"), data), "at byte 10: the npy header: dtype '>f4'"},
           Case{"int.npy", "", npy(npy_dict("<i4", "(4, 3)"), data), "at byte 10: the npy header: dtype '<i4'"},
           Case{"fortran.npy", "", npy(npy_dict("<f4", "(4, 3)", true), data), "at byte 10: the npy header: a Fortran-order array"},
           Case{"shape2.npy", "", npy(npy_dict("<f4", "(6, 2)"), data), "at byte 10: the npy header: shape (6, 2): sdfc reads points as an (N, 3) array"},
           Case{"shape1.npy", "", npy(npy_dict("<f4", "(12,)"), data), "at byte 10: the npy header: shape (12,)"},
           Case{"trunc.npy", "", npy(npy_dict("<f4", "(5, 3)"), data), "at byte 176: the input ends 1 points before the 5"},
           Case{"extra.npy", "", npy(npy_dict("<f4", "(3, 3)"), data), "at byte 164: bytes after the 3 points the npy header declares"},
           Case{"dict.npy", "", npy("{'descr': '<f4', 'shape': (4, 3) 'x'}", data), "at byte 43: the npy header: expected ',' or '}'"},
           Case{"key.npy", "", npy("{'descr': '<f4', 'colour': 1}", data), "at byte 27: the npy header: an unknown key 'colour'"},
       }) {
    std::string in = temp_file(k.name, k.bytes), out = temp_file("kept.out", "old"), err;
    EXPECT_EQ(run_sdfc("eval " + scene + " " + k.flags + " --points " + in + " -o " + out, nullptr, &err), 1) << k.name;
    EXPECT_NE(err.find(in + ": error: " + k.want), std::string::npos) << k.name << "\n" << err;
    EXPECT_EQ(read_file(out), "old") << k.name;
  }
}

// The line limit just under and just over; a text input with no line end in
// sight (/dev/zero) stops at it.
TEST(EvalIo, LineLengthLimit) {
  std::string scene = temp_file("s.sdf", "scene = sphere(1)\n"), out, err;
  const size_t limit = size_t{1} << 20;
  std::string line = "2 0" + std::string(limit - 5, ' ') + " 0";
  ASSERT_EQ(line.size(), limit);
  EXPECT_EQ(run_sdfc("eval " + scene + " --points " + temp_file("under.txt", "0 0 0\n" + line + "\n"), &out, &err), 0) << err;
  EXPECT_EQ(out, "-1\n1\n");
  std::string over = temp_file("over.txt", "0 0 0\n" + line + " \n");
  EXPECT_EQ(run_sdfc("eval " + scene + " --points " + over, &out, &err), 1);
  EXPECT_NE(err.find(over + ":2:1: error: a line longer than the limit of 1 MiB"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --points /dev/zero", &out, &err), 1);
  EXPECT_NE(err.find("/dev/zero:1:1: error: a line longer than the limit of 1 MiB"), std::string::npos) << err;
}

TEST(EvalIo, FlagsAndTheirLimits) {
  std::string scene = temp_file("s2.sdf", "scene = sphere(1)\n"), out, err;
  std::string pts = temp_file("p.txt", "2 0 0\n");
  EXPECT_EQ(run_sdfc("eval " + scene + " --threads 256 --points " + pts, &out), 0);
  EXPECT_EQ(out, "1\n");
  EXPECT_EQ(run_sdfc("eval " + scene + " --threads 257 --points " + pts, &out, &err), 2);
  EXPECT_NE(err.find("--threads 257 is over the limit of 256"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --threads 0 --points " + pts), 2);
  EXPECT_EQ(run_sdfc("eval " + scene + " --format f16 --points " + pts, &out, &err), 2);
  EXPECT_NE(err.find("--format expects text, f32, f64 or npy, got 'f16'"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --output-format npy --points " + pts, &out, &err), 2);
  EXPECT_NE(err.find("npy output needs the number of points"), std::string::npos) << err;
  // --at goes to any format; npy knows the count.
  ASSERT_EQ(run_sdfc("eval " + scene + " --output-format npy --at 2,0,0 0,0,3", &out), 0);
  EXPECT_EQ(read_npy(out).data, raw(std::vector<float>{1, 2}));
  EXPECT_EQ(run_sdfc("eval " + scene + " --points " + pts + " -o " + scene, &out, &err), 2);
  EXPECT_EQ(read_file(scene), "scene = sphere(1)\n");
}

}  // namespace
}  // namespace sdf::test
