// sdfc render's and sdfc trace's command line: every flag's good and bad
// values (exit statuses and messages), the camera flags, --shard, the
// progress lines and the render report's warnings. The real binary runs;
// tests that draw are named Gpu...
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <set>

#include "shader.h"
#include "test_util.h"

namespace sdf::test {
namespace {

std::string sphere_scene(const TempDir& d) {
  std::string p = d / "s.sdf";
  write_file(p, "scene = sphere(1)\n");
  return p;
}

// A usage error (exit 2) whose message holds `says`; nothing is drawn, so
// these run without GL.
void expect_usage(const std::string& args, const std::string& says) {
  std::string err;
  EXPECT_EQ(run_sdfc(args, nullptr, &err), 2) << args << "\n" << err;
  EXPECT_NE(err.find(says), std::string::npos) << args << "\n" << err;
}

TEST(RenderCli, CameraFlagsTakeStrictVectors) {
  TempDir d("vec");
  std::string r = "render " + sphere_scene(d) + " -o " + (d / "x.png") + " --size 8x8 ";
  expect_usage(r + "--eye 1,2", "--eye expects X,Y,Z: three finite numbers with one comma between them, got '1,2'");
  expect_usage(r + "--eye 1,2,3,4", "more than three numbers");
  expect_usage(r + "--eye 1,,3", "'' is not a number");
  expect_usage(r + "--eye a,b,c", "'a' is not a number");
  expect_usage(r + "--eye 1,2,inf", "'inf' is not a finite number");
  expect_usage(r + "--eye 1e999,0,0", "'1e999' is beyond the range of a double (about 1.8e308)");
  expect_usage(r + "--eye '1, 2,3'", "' 2' is not a number");
  expect_usage(r + "--target 0,0", "--target expects X,Y,Z");
  expect_usage(r + "--up 0,1", "--up expects X,Y,Z");
  expect_usage(r + "--up 0,0,0", "the camera's up vector is zero");
  expect_usage(r + "--eye 0,5,0 --target 0,0,0", "is parallel to its view direction");
  expect_usage(r + "--eye 1,1,1 --target 1,1,1", "the camera's eye and target are the same point (1, 1, 1)");
  EXPECT_FALSE(std::filesystem::exists(d / "x.png"));
}

TEST(RenderCli, FovAaViewShardAndBackendValues) {
  TempDir d("flags");
  std::string r = "render " + sphere_scene(d) + " -o " + (d / "x.png") + " --size 8x8 ";
  for (const char* fov : {"0", "180", "-5", "abc", "nan", "1e999"})
    expect_usage(r + "--fov " + fov, "--fov expects the vertical field of view in degrees");
  expect_usage(r + "--aa 0", "--aa must be from 1 to 8 (N x N samples per pixel), got 0");
  expect_usage(r + "--aa 9", "--aa must be from 1 to 8");
  for (const char* bad : {"two", "+2", "' 2'", "0x2", "2e0", "4294967298"}) expect_usage(r + "--aa " + bad, "--aa");
  for (const char* bad : {"-1", "+2", "0x2", "1e1", "4294967298"}) expect_usage(r + "--frames " + bad, "--frames");
  expect_usage(r + "--view bogus", "--view must be one of " + render::view_names() + ", error; got 'bogus'");
  for (const char* bad : {"1", "a/b", "1/", "/4", "-1/4", "1/2/3", "1.5/4", "+1/4", "1/+4", "' 1/4'", "0x1/4"})
    expect_usage(r + "--shard " + bad, "--shard expects I/N");
  expect_usage(r + "--shard 4/4", "the index I must be from 0 to N - 1 = 3");
  expect_usage(r + "--shard 0/0", "the number of machines N must be from 1 to 100000");
  expect_usage(r + "--backend cpux", "--backend must be auto, egl-device, egl-surfaceless, osmesa or cpu");
  expect_usage("probe " + sphere_scene(d) + " --at 0,0,0 --backend cpu", "--backend cpu is for render");
  // cpu passes the flag checks (whether it renders is the CPU renderer's
  // business): a bad --aa beside it is still the error.
  expect_usage(r + "--backend cpu --aa 9", "--aa must be from 1 to 8");
  EXPECT_NE(run_sdfc(r + "--backend cpu"), 2);
}

TEST(RenderCli, TraceValidatesItsArguments) {
  TempDir d("trace");
  std::string t = "trace " + sphere_scene(d) + " ";
  EXPECT_EQ(run_sdfc(t), 2);  // --pixel is required
  expect_usage(t + "--pixel 320,10 --size 320x180", "--pixel 320,10 is outside the 320x180 image: x from 0 to 319, y from 0 to 179");
  expect_usage(t + "--pixel 10,180 --size 320x180", "is outside the 320x180 image");
  for (const char* bad : {"1.5,2", "1", "1,2,3", "a,b", ",2", "-1,0", "+1,+1", "' 1,1'", "1,0x1", "1e0,1", "-0,0"})
    expect_usage(t + "--pixel " + bad, "--pixel expects X,Y");
  expect_usage(t + "--pixel 1,1 --size 0x5", "--size 0x5 is out of range");
  // Sizes are plain decimal: no sign, space or exponent, nothing that wraps
  // around to a small number.
  for (const char* bad : {"-18446744073709551615x10", "18446744073709551617x10", "' 10x10'", "'10x10 '", "+10x10",
                          "10x+10", "10x10x", "10X10", "1e1x10", "0x10x10", "x10", "10x"})
    expect_usage(t + "--pixel 1,1 --size " + bad, "--size expects WIDTHxHEIGHT");
  expect_usage(t + "--pixel 1,1 --size 16385x1", "each side from 1 to 16384, at most 64 Mpixels in all");
  expect_usage(t + "--pixel 1,1 --size 16384x4097", "at most 64 Mpixels");
  expect_usage(t + "--pixel 1,1 --set render.steps=10 --set render.steps=20", "both set 'render.steps'");
  expect_usage(t + "--pixel 1,1 --eye 1,2", "--eye expects X,Y,Z");
  expect_usage(t + "--pixel 1,1 --fov 200", "--fov expects");
  expect_usage(t + "--pixel 1,1 --set r=1", "the scene has no param 'r'");
  EXPECT_NE(run_sdfc(t + "--pixel 0,0 --size 8x8"), 2) << "a good pixel passes the checks";
}

// The bytes of a rendered PNG; the test fails on a bad exit.
std::string render_png(const std::string& args, const std::string& out, std::string* err = nullptr) {
  std::string e;
  int rc = run_sdfc("render " + args + " -o " + out, nullptr, &e);
  EXPECT_EQ(rc, 0) << args << "\n" << e;
  if (err) *err = e;
  return rc == 0 ? read_file(out) : "";
}

TEST(RenderCli, GpuGoodCameraValuesChangeTheImage) {
  TempDir d("cam");
  std::string s = sphere_scene(d) + " --size 32x18 ";
  std::string framed = render_png(s, d / "a.png");
  std::string given = render_png(s + "--eye 0,0,5 --target 0,0,0", d / "b.png");
  std::string moved = render_png(s + "--eye 0,0,5 --target 0.5,0,0", d / "c.png");
  std::string up = render_png(s + "--eye 0,0,5 --target 0.5,0,0 --up 1,1,0", d / "e.png");
  std::string fov = render_png(s + "--eye=-1,-2,6 --target 0,0,0 --fov 20", d / "f.png");
  ASSERT_FALSE(framed.empty());
  std::set<std::string> all = {framed, given, moved, up, fov};
  EXPECT_EQ(all.size(), 5u) << "every camera draws a different image";
  EXPECT_EQ(render_png(s + "--eye 0,0,5 --target 0,0,0", d / "g.png"), given) << "and the same camera the same one";
  for (const char* ok : {"--aa 1", "--aa 8", "--view shaded", "--view stats", "--fov 1", "--fov 179"})
    EXPECT_FALSE(render_png(s + ok, d / "h.png").empty()) << ok;
}

TEST(RenderCli, GpuVerboseSaysWhereTheCameraIsAndWhy) {
  TempDir d("verbose");
  std::string err;
  render_png(sphere_scene(d) + " --size 16x9 -v", d / "a.png", &err);
  EXPECT_NE(err.find("sdfc: camera framed automatically at eye ("), std::string::npos) << err;
  EXPECT_NE(err.find("the scene's finite part lies within"), std::string::npos) << err;
  render_png(sphere_scene(d) + " --size 16x9 -v --eye 0,0,5", d / "a.png", &err);
  EXPECT_NE(err.find("sdfc: camera at eye (0, 0, 5), target (0, 0, 0), up (0, 1, 0), fov 58.11 (as given)"),
            std::string::npos)
      << err;
  std::string plane = d / "plane.sdf";
  write_file(plane, "scene = plane(vec3(0, 1, 0), 0)\n");
  render_png(plane + " --size 16x9 -v", d / "a.png", &err);
  EXPECT_NE(err.find("no bounded part, only a ground"), std::string::npos) << err;
}

TEST(RenderCli, GpuTheCameraInsideASolidIsWarnedAbout) {
  TempDir d("inside");
  std::string err;
  render_png(sphere_scene(d) + " --size 16x9 --eye 0,0,0.5 --target 0,0,-1", d / "a.png", &err);
  EXPECT_NE(err.find("sdfc: warning: the camera is inside a solid: the field at the eye (0, 0, 0.5) is -0.5 < 0"),
            std::string::npos)
      << err;
  render_png(sphere_scene(d) + " --size 16x9 --eye 0,0,5", d / "a.png", &err);
  EXPECT_EQ(err.find("warning"), std::string::npos) << err;
}

// Settings whose worst case per pixel passes llvmpipe's 65,535 loop
// iterations are warned about; the defaults (241) are not.
TEST(RenderCli, GpuTooManyLoopIterationsPerPixelAreWarnedAbout) {
  TempDir d("loops");
  std::string heavy = d / "heavy.sdf", err;
  write_file(heavy, "render { steps = 2048; aa = 8 }\nscene = sphere(1)\n");
  render_png(heavy + " --size 8x8 --eye 0,0,5", d / "a.png", &err);
  EXPECT_NE(err.find("loop iterations"), std::string::npos) << err;
  EXPECT_NE(err.find("llvmpipe silently stops a shader after 65535"), std::string::npos) << err;
  render_png(sphere_scene(d) + " --size 8x8 --eye 0,0,5", d / "a.png", &err);
  EXPECT_EQ(err.find("loop iterations"), std::string::npos) << err;
}

TEST(RenderCli, GpuANaNFieldIsReportedNotShownAsSky) {
  TempDir d("nan");
  std::string scene = d / "nan.sdf";
  write_file(scene, "scene = sphere(1) + log(-1 - abs(p.x))\n");
  std::string err;
  render_png(scene + " --size 16x9", d / "a.png", &err);
  EXPECT_NE(err.find("sdfc: warning: every pixel is non-finite (magenta)"), std::string::npos) << err;
  EXPECT_NE(err.find("the field is NaN at the camera's eye"), std::string::npos) << err;
}

// Whether this build's renderer draws the stats view the report reads.
bool has_stats_view() {
  render::RenderSettings a, b;
  b.view = render::View::Stats;
  ShaderMain x = render::march_main(a), y = render::march_main(b);
  return x.defines != y.defines || std::string_view(x.text) != std::string_view(y.text);
}

TEST(RenderCli, GpuNothingHitIsWarnedAbout) {
  TempDir d("nothing");
  std::string err;
  render_png(sphere_scene(d) + " --size 16x9 --eye 0,0,5 --target 0,0,10", d / "a.png", &err);
  if (!has_stats_view()) {
    EXPECT_EQ(err.find("the camera sees nothing"), std::string::npos) << "no stats view, no claim: " << err;
    GTEST_SKIP() << "this build's march template draws no stats view yet (the render helper's work)";
  }
  EXPECT_NE(err.find("sdfc: warning: the camera sees nothing"), std::string::npos) << err;
}

std::set<std::string> files_in(const TempDir& d) {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(d.path)) out.insert(e.path().filename().string());
  return out;
}

TEST(RenderCli, GpuShardWritesExactlyItsFrames) {
  TempDir d("shard"), scenes("shard_scene");
  std::string s = sphere_scene(scenes) + " --size 8x8 --frames 7 -o " + (d / "f_%04d.png");
  std::string err;
  ASSERT_EQ(run_sdfc("render " + s + " --shard 1/3", nullptr, &err), 0) << err;
  EXPECT_EQ(files_in(d), (std::set<std::string>{"f_0001.png", "f_0004.png"}));
  ASSERT_EQ(run_sdfc("render " + s + " --shard 0/3", nullptr, &err), 0) << err;
  ASSERT_EQ(run_sdfc("render " + s + " --shard 2/3", nullptr, &err), 0) << err;
  EXPECT_EQ(files_in(d).size(), 7u) << "three shards write the whole animation";
  std::filesystem::remove_all(d.path);
  std::filesystem::create_directories(d.path);
  ASSERT_EQ(run_sdfc("render " + s + " --shard 9/10", nullptr, &err), 0) << err;
  EXPECT_NE(err.find("shard 9/10 of 7 frames has no frame to render"), std::string::npos) << err;
  EXPECT_TRUE(files_in(d).empty());
}

TEST(RenderCli, GpuAnimationsPrintAPlainProgressLinePerFrame) {
  TempDir d("progress");
  std::string err;
  ASSERT_EQ(run_sdfc("render " + sphere_scene(d) + " --size 8x8 --frames 3 -o " + (d / "f_%d.png"), nullptr, &err), 0)
      << err;
  for (int i = 1; i <= 3; ++i)
    EXPECT_NE(err.find("sdfc: frame " + std::to_string(i) + " of 3 written (" + (d / ("f_" + std::to_string(i - 1) + ".png")) +
                       "), "),
              std::string::npos)
        << err;
  EXPECT_NE(err.find("frames/s, about 0 s left\n"), std::string::npos) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos) << "not a terminal: no carriage returns";
  ASSERT_EQ(run_sdfc("render " + sphere_scene(d) + " --size 8x8 -o " + (d / "one.png"), nullptr, &err), 0);
  EXPECT_EQ(err.find("frame"), std::string::npos) << "one image has no progress line: " << err;
}

TEST(RenderCli, GpuOnATerminalTheProgressLineIsRedrawnInPlace) {
  TempDir d("tty");
  std::string log = d / "tty.txt";
  // script(1) gives sdfc a terminal for stderr.
  std::string cmd = "script -qec '" + std::string(SDFC_BINARY) + " render " + sphere_scene(d) + " --size 8x8 --frames 3 -o " +
                    (d / "f_%d.png") + "' /dev/null > " + log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(log);
  std::string out = read_file(log);
  EXPECT_NE(out.find("\rsdfc: 1/3 frames (33%), "), std::string::npos) << out;
  EXPECT_NE(out.find("\rsdfc: 3/3 frames (100%), "), std::string::npos) << out;
  EXPECT_EQ(out.find("frame 1 of 3 written"), std::string::npos) << out;
}

// ---- One program per scene for every frame (issue 11, part 5): time and
// params reach the shader as uniforms only. --verbose names each program
// compiled and linked; a render of N frames links the shaded view's once
// (and the stats view's once: the report's).

// The views of the programs a --verbose render's stderr says were linked, in order.
std::vector<std::string> linked_views(const std::string& err) {
  std::vector<std::string> views;
  const std::string key = " compiled and linked (";
  for (size_t at = err.find(key); at != std::string::npos; at = err.find(key, at + 1))
    views.push_back(err.substr(at + key.size(), err.find(' ', at + key.size()) - at - key.size()));
  return views;
}

// Renders `args` as an animation of `frames` frames at 32x18 with --verbose;
// the views linked.
std::vector<std::string> animation_links(const TempDir& d, const std::string& args, int frames) {
  std::string err;
  EXPECT_EQ(run_sdfc("render " + args + " --size 32x18 --verbose --frames " + std::to_string(frames) + " -o " + (d / "f_%d.png"),
                     nullptr, &err),
            0)
      << err;
  for (int i = 0; i < frames; ++i) EXPECT_TRUE(std::filesystem::exists(d / ("f_" + std::to_string(i) + ".png"))) << i;
  return linked_views(err);
}

TEST(RenderCli, GpuAnAnimatedExampleLinksOneProgramForAllFrames) {
  TempDir d("anim_once");
  // hall: tentacles waving with t, its material's bump, fbm detail.
  EXPECT_EQ(animation_links(d, source_dir() + "/examples/hall.sdf", 4), (std::vector<std::string>{"shaded", "stats"}));
}

TEST(RenderCli, GpuAnExampleWithParamsLinksOneProgramForAllFrames) {
  TempDir d("param_once");
  std::string twisted = source_dir() + "/examples/twisted_column.sdf";
  EXPECT_EQ(animation_links(d, twisted + " --set rate=3.5", 3), (std::vector<std::string>{"shaded", "stats"}));
  EXPECT_EQ(animation_links(d, source_dir() + "/examples/arms_noisy.sdf --set bulge=1.2 --set wave=0", 3),
            (std::vector<std::string>{"shaded", "stats"}));
}

// A light's shadows entry that follows t (off, then on) once made a frame
// link a second program (its shadow code was switched by a define); now the
// code stays and the uniform switches it. Each frame is the very image a
// render of that time alone gives.
TEST(RenderCli, GpuShadowsThatFollowTimeKeepOneProgramAndTheRightImages) {
  TempDir d("shadow_once");
  std::string scene = d / "s.sdf";
  write_file(scene,
             "camera { eye = vec3(0, 2.5, 4); target = vec3(0, 0, 0) }\n"
             "light key { direction = vec3(0.5, 1, 0.3); shadows = step(0.15, t) }\n"
             "scene = union(plane(vec3(0, 1, 0), 0.5), translate(sphere(0.5), vec3(0, 0.1 * t, 0)))\n");
  EXPECT_EQ(animation_links(d, scene + " --fps 10", 4), (std::vector<std::string>{"shaded", "stats"}));
  for (int i = 0; i < 4; ++i) {
    std::string one = d / ("one_" + std::to_string(i) + ".png"), err;
    ASSERT_EQ(run_sdfc("render " + scene + " --size 32x18 --time 0." + std::to_string(i) + " -o " + one, nullptr, &err), 0) << err;
    EXPECT_EQ(read_file(d / ("f_" + std::to_string(i) + ".png")), read_file(one)) << "frame " << i << " at t = 0." << i;
  }
  // The shadow appears between frames 1 and 2: the images show it.
  std::string off = d / "off.png", err;
  ASSERT_EQ(run_sdfc("render " + scene + " --size 32x18 --time 0.2 --set render.shadows=0 -o " + off, nullptr, &err), 0) << err;
  EXPECT_NE(read_file(d / "f_2.png"), read_file(off)) << "frame 2 casts its shadow";
}

// Frames wider than a tile (256 pixels) are drawn in several draws, all of
// the one program.
TEST(RenderCli, GpuEveryTileOfEveryFrameUsesTheOneProgram) {
  TempDir d("tiles_once");
  std::string err;
  ASSERT_EQ(run_sdfc("render " + sphere_scene(d) + " --size 600x300 --frames 2 --verbose -o " + (d / "f_%d.png"), nullptr, &err),
            0)
      << err;
  EXPECT_EQ(linked_views(err), (std::vector<std::string>{"shaded", "stats"})) << err;
}

}  // namespace
}  // namespace sdf::test
