// sdfc html (render/viewer.h): the page is one self-contained,
// deterministic file; in headless Chromium (software WebGL2 on SwiftShader)
// its canvas matches `sdfc render` of the same scene and camera (llvmpipe),
// a param set through the test hook reaches the shader, and a shader that
// fails to compile shows on the page.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <thread>
#include <cctype>

#include "browser_util.h"
#include "render_test_util.h"
#include "test_util.h"
#include "viewer.h"

namespace fs = std::filesystem;

namespace sdf::test {
namespace {

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("sdfc_viewer_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string example(const std::string& name) { return source_dir() + "/examples/" + name + ".sdf"; }

// ---- The page as a file.

// Whether text has `name` followed by optional spaces and '=', in any case.
bool has_attribute(std::string text, const std::string& name) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    size_t i = at + name.size();
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n')) ++i;
    if (i < text.size() && text[i] == '=') return true;
  }
  return false;
}

TEST(ViewerPage, SelfContainedAndDeterministic) {
  fs::path d = fresh_dir("page");
  for (const char* name : {"combination", "arms_bulge", "instances"}) {
    std::string a = (d / (std::string(name) + "_a.html")).string(), b = (d / (std::string(name) + "_b.html")).string();
    ASSERT_EQ(run_sdfc("html " + example(name) + " -o " + a), 0) << name;
    ASSERT_EQ(run_sdfc("html " + example(name) + " -o " + b), 0) << name;
    std::string page = read_file(a);
    EXPECT_EQ(page, read_file(b)) << name << ": two runs gave different bytes";
    EXPECT_EQ(page.find("http://"), std::string::npos) << name;
    EXPECT_EQ(page.find("https://"), std::string::npos) << name;
    // Nothing is loaded: no src or href attribute at all, no <link>, no import.
    EXPECT_FALSE(has_attribute(page, "src")) << name;
    EXPECT_FALSE(has_attribute(page, "href")) << name;
    EXPECT_EQ(page.find("<link"), std::string::npos) << name;
    EXPECT_EQ(page.find("import("), std::string::npos) << name;
    EXPECT_NE(page.find("<canvas"), std::string::npos) << name;
    EXPECT_NE(page.find("webgl2"), std::string::npos) << name;
  }
  fs::remove_all(d);
}

TEST(ViewerPage, CarriesParamsViewsAndTime) {
  Compilation c = compile_ok("param r = 0.5 in [0.1, 2]\nscene = sphere(r + 0.1 * sin(t))\n", "p.sdf");
  std::string page = render::viewer_page(*c.scene, {.scene_name = "p.sdf"});
  EXPECT_NE(page.find(R"({"name":"r","value":0.5,"lo":0.10000000000000001,"hi":2})"), std::string::npos);
  EXPECT_NE(page.find(R"("time":true)"), std::string::npos);
  for (const render::ViewInfo& v : render::kViews) {  // the table's viewer views, and no other
    std::string entry = "{\"name\":\"" + std::string(v.name) + "\",\"source\":";
    EXPECT_EQ(page.find(entry) != std::string::npos, v.viewer) << v.name;
  }
  EXPECT_NE(page.find("<title>p.sdf - sdfc</title>"), std::string::npos);
  EXPECT_NE(page.find("<h1>p.sdf</h1>"), std::string::npos);
  EXPECT_EQ(page.find("SDF_TITLE"), std::string::npos);
  EXPECT_EQ(page.find("SDF_DATA"), std::string::npos);
  // The webgl2 target is self-contained: no value the page would need sdfc's
  // host for (hoisted nodes, per-frame roots, tables), here where sin(t) and
  // the hall's wave * t would be hoisted for gl330.
  Compilation hall = compile_ok(read_file(example("hall")), "hall.sdf");
  for (const std::string& text : {page, render::viewer_page(*hall.scene)})
    for (const char* source : {"hoisted", "root", "table", "points"})
      EXPECT_EQ(text.find(std::string(R"("source":")") + source + "\""), std::string::npos) << source;
  // A name that would close the script or open a tag is escaped.
  std::string odd = render::viewer_page(*c.scene, {.scene_name = "</script><b>.sdf"});
  EXPECT_EQ(odd.find("</script><b>"), std::string::npos);
}

TEST(ViewerCli, RefusesItsInputAsOutput) {
  fs::path d = fresh_dir("cli");
  fs::path scene = d / "s.sdf";
  write_file(scene, "scene = sphere(1)\n");
  std::string err;
  EXPECT_NE(run_sdfc("html " + scene.string() + " -o " + scene.string(), nullptr, &err), 0);
  EXPECT_EQ(read_file(scene), "scene = sphere(1)\n") << "the input was overwritten";
  EXPECT_FALSE(err.empty());
  fs::remove_all(d);
}

TEST(ViewerCli, BadSceneGivesLocatedDiagnosticsAndNoFile) {
  fs::path d = fresh_dir("bad");
  fs::path scene = d / "bad.sdf", out = d / "bad.html";
  write_file(scene, "scene = union(spehre(1.0), box(vec3(1)))\n");
  std::string err;
  EXPECT_NE(run_sdfc("html " + scene.string() + " -o " + out.string(), nullptr, &err), 0);
  EXPECT_NE(err.find("bad.sdf:1:15: error[E"), std::string::npos) << err;
  EXPECT_NE(err.find("spehre"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out)) << "a page was written for a scene that does not compile";
  fs::remove_all(d);
}

// ---- Headless Chromium.

// The hit mask of a normals view: sky is black there, a hit never is
// (n * 0.5 + 0.5 of a unit vector has a component of at least 0.21).
std::vector<bool> hit_mask(const Image& normals) {
  std::vector<bool> hit(normals.rgba.size() / 4);
  for (size_t i = 0; i < hit.size(); ++i)
    hit[i] = normals.rgba[i * 4] != 0 || normals.rgba[i * 4 + 1] != 0 || normals.rgba[i * 4 + 2] != 0;
  return hit;
}

constexpr int kW = 160, kH = 90;
const std::string kSize = std::to_string(kW) + "x" + std::to_string(kH);

struct Frames {
  Image shaded, normals;
};

// `sdfc render` of the scene, shaded and normals, at kSize (extra: more flags).
Frames rendered(const std::string& scene, const fs::path& dir, const std::string& extra = "") {
  Frames f;
  for (const char* view : {"shaded", "normals"}) {
    fs::path png = dir / (std::string(view) + ".png");
    std::string err;
    EXPECT_EQ(run_sdfc("render " + scene + " --size " + kSize + " --view " + view + " " + extra + " -o " + png.string(),
                       nullptr, &err), 0) << err;
    auto img = read_png(png);
    EXPECT_TRUE(img) << png;
    (view[0] == 's' ? f.shaded : f.normals) = img.value_or(Image{});
  }
  return f;
}

// The page's frames, shaded and normals, at kSize (hook: more of the test
// hook's fragment); no error on the page (its own errors: a script error, a
// GL error, a shader that did not compile).
Frames in_browser(const std::string& scene, const fs::path& dir, const std::string& hook = "") {
  fs::path page = dir / "page.html";
  EXPECT_EQ(run_sdfc("html " + scene + " -o " + page.string()), 0);
  Browser b = load_in_chromium(page, "test=" + kSize + "&views=shaded,normals" + hook);
  EXPECT_TRUE(b.finished) << "chromium did not finish in time: " << b.dom.substr(0, 400);
  EXPECT_NE(pre_text(b.dom, "done"), "") << "chromium (wait status " << b.status << ") gave no page: " << b.dom.substr(0, 400);
  EXPECT_EQ(pre_text(b.dom, "errors"), "") << scene;
  EXPECT_EQ(pre_text(b.dom, "done"), "errors=0");
  Frames f;
  for (const char* view : {"shaded", "normals"}) {
    Image img{.width = kW, .height = kH, .rgba = base64_decode(pre_text(b.dom, std::string("result-") + view))};
    EXPECT_EQ(img.rgba.size(), size_t(kW * kH * 4)) << scene << " " << view;
    (view[0] == 's' ? f.shaded : f.normals) = img;
  }
  return f;
}

struct Agreement {
  double mask = 0, psnr = 0;
};

Agreement agreement(const Frames& page, const Frames& ref) {
  std::vector<bool> a = hit_mask(page.normals), b = hit_mask(ref.normals);
  size_t same = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) same += a[i] == b[i];
  return {.mask = a.empty() ? 0 : double(same) / double(a.size()), .psnr = psnr(page.shaded, ref.shaded)};
}

void expect_agrees(const std::string& name, const Agreement& g) {
  EXPECT_GE(g.mask, 0.99) << name << ": hit masks agree on " << 100 * g.mask << "% of pixels, PSNR " << g.psnr << " dB";
  EXPECT_GE(g.psnr, 35.0) << name << ": PSNR " << g.psnr << " dB (masks " << 100 * g.mask << "%)";
  std::printf("[ viewer   ] %s: masks agree on %.2f%%, PSNR %.1f dB\n", name.c_str(), 100 * g.mask, g.psnr);
}

// Combination: plain shapes; arms_bulge: a param and materials;
// twisted_column: materials and a twist, whose step field (step_bounds.h)
// the page must draw as render does.
TEST(ViewerBrowserGpu, CanvasMatchesRender) {
  ASSERT_FALSE(chromium_binary().empty()) << "no chromium on PATH (setup.sh installs it)";
  for (const char* name : {"combination", "arms_bulge", "twisted_column"}) {
    fs::path d = fresh_dir(name);
    Frames page = in_browser(example(name), d), ref = rendered(example(name), d);
    expect_agrees(name, agreement(page, ref));
    fs::remove_all(d);
  }
}

// Every view the table puts in the page (views.def's viewer column)
// compiles and draws in the browser: no error, a whole frame, not one colour.
TEST(ViewerBrowserGpu, EveryViewerViewDraws) {
  ASSERT_FALSE(chromium_binary().empty()) << "no chromium on PATH (setup.sh installs it)";
  fs::path d = fresh_dir("views");
  fs::path page = d / "page.html";
  ASSERT_EQ(run_sdfc("html " + example("combination") + " -o " + page.string()), 0);
  std::string names;
  for (const render::ViewInfo& v : render::kViews)
    if (v.viewer) names += (names.empty() ? "" : ",") + std::string(v.name);
  Browser b = load_in_chromium(page, "test=" + kSize + "&views=" + names);
  EXPECT_TRUE(b.finished) << "chromium did not finish in time: " << b.dom.substr(0, 400);
  EXPECT_EQ(pre_text(b.dom, "errors"), "");
  EXPECT_EQ(pre_text(b.dom, "done"), "errors=0");
  for (const render::ViewInfo& v : render::kViews) {
    if (!v.viewer) continue;
    std::vector<uint8_t> rgba = base64_decode(pre_text(b.dom, std::string("result-") + v.name));
    ASSERT_EQ(rgba.size(), size_t(kW * kH * 4)) << v.name;
    bool one_colour = true;
    for (size_t i = 4; i < rgba.size() && one_colour; ++i) one_colour = rgba[i] == rgba[i % 4];
    EXPECT_FALSE(one_colour) << v.name;
  }
  fs::remove_all(d);
}

// R3-4: a scene named as markup that would switch the tokenizer of the
// page's <script> ("<!--<script>") or close it: the page still runs, and
// draws what the same scene under a plain name draws.
TEST(ViewerBrowserGpu, AMarkupNameLeavesThePageRunning) {
  ASSERT_FALSE(chromium_binary().empty()) << "no chromium on PATH (setup.sh installs it)";
  fs::path d = fresh_dir("markup");
  std::string text = read_file(example("combination"));
  write_file(d / "<!--<script>.sdf", text);
  write_file(d / "plain.sdf", text);
  Frames hostile = in_browser("'" + (d / "<!--<script>.sdf").string() + "'", d);
  Frames plain = in_browser((d / "plain.sdf").string(), d);
  EXPECT_EQ(hostile.shaded.rgba, plain.shaded.rgba);
  fs::remove_all(d);
}

// A param and the time set through the hook reach the shader: the page
// matches `render --set --time` and differs from the default.
TEST(ViewerBrowserGpu, ParamAndTimeReachShader) {
  ASSERT_FALSE(chromium_binary().empty()) << "no chromium on PATH (setup.sh installs it)";
  fs::path d = fresh_dir("param");
  std::string scene = (d / "pulse.sdf").string();
  write_file(scene,
             "param r = 0.6 in [0.2, 1.2]\n"
             // render frames a scene without a camera at the frame's t and
             // params, the page at the defaults': the same camera for both.
             "camera { eye = vec3(2.5, 1.5, 3.5); target = vec3(0, 0, 0); fov = 50 }\n"
             "material red { color = vec3(0.8, 0.2, 0.1); specular = 0.5 }\n"
             "scene = union(paint(translate(sphere(r + 0.3 * sin(2 * t)), vec3(0, 0.2 * t, 0)), red), plane(vec3(0, 1, 0), 1))\n");
  Frames page = in_browser(scene, d, "&set=r:0.9&t=1.3");
  Frames ref = rendered(scene, d, "--set r=0.9 --time 1.3");
  Frames plain = rendered(scene, d);
  expect_agrees("r = 0.9 at t = 1.3", agreement(page, ref));
  double moved = psnr(page.shaded, plain.shaded);
  EXPECT_LT(moved, 30.0) << "the image at r = 0.9, t = 1.3 is close to the default's (" << moved
                         << " dB): the param or the time did not reach the shader";
  fs::remove_all(d);
}

// A fragment shader that does not compile is reported on the page (with
// the driver's log), not drawn as a black canvas.
TEST(ViewerBrowserGpu, ShaderErrorIsShown) {
  ASSERT_FALSE(chromium_binary().empty()) << "no chromium on PATH (setup.sh installs it)";
  fs::path d = fresh_dir("broken");
  Compilation c = compile_ok("scene = sphere(1)\n");
  std::string page = render::viewer_page(*c.scene);
  std::string key = R"("source":"#version 300 es\n)";
  size_t at = page.find(key);
  ASSERT_NE(at, std::string::npos);
  page.insert(at + key.size(), R"(not glsl;\n)");
  write_file(d / "broken.html", page);
  Browser b = load_in_chromium(d / "broken.html", "test=16x9");
  EXPECT_TRUE(b.finished);
  std::string errors = pre_text(b.dom, "errors");
  EXPECT_NE(errors.find("the shaded view's fragment shader did not compile"), std::string::npos) << errors;
  EXPECT_NE(errors.find("syntax error"), std::string::npos) << errors;
  EXPECT_EQ(pre_text(b.dom, "result-shaded"), "");
  fs::remove_all(d);
}

}  // namespace
}  // namespace sdf::test
