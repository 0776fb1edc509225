// embed: sdfc as a library. Compiles a scene from a string, prints the
// diagnostics of a broken one, evaluates points in float and double, writes
// the gl330 shader and renders a small image to a PPM.
//
// usage: embed OUTDIR [cpu]
// Writes OUTDIR/sphere.sdf and OUTDIR/broken.sdf (the texts it compiles, for
// comparing with the sdfc command), OUTDIR/sphere.frag and OUTDIR/sphere.ppm;
// "cpu" renders with the CPU renderer, else GL with the CPU as the fallback.
#include <sdfc/sdfc.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace {

const char* kScene =
    "// a sphere on a floor\n"
    "param radius = 1.0 in [0.5, 2.0]\n"
    "scene = min(sphere(radius), p.y + 1.0)\n";

const char* kBroken =
    "param radius = 1.0 in [0.5, 2.0]\n"
    "scene = spehre(radius)\n";

bool write_ppm(const std::string& path, const sdfc::Image& img) {
  std::ofstream out(path, std::ios::binary);
  out << "P6\n" << img.width << " " << img.height << "\n255\n";
  for (size_t i = 0; i < img.rgba.size(); i += 4) out.write(reinterpret_cast<const char*>(&img.rgba[i]), 3);
  return static_cast<bool>(out);
}

int fail(const std::string& what) {
  std::fprintf(stderr, "embed: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return fail("usage: embed OUTDIR [cpu]");
  std::string dir = argv[1];
  bool cpu = argc > 2 && std::string(argv[2]) == "cpu";

  std::ofstream(dir + "/sphere.sdf") << kScene;
  std::ofstream(dir + "/broken.sdf") << kBroken;

  // A broken scene: diagnostics as data.
  sdfc::Compiled bad = sdfc::compile(kBroken, {.name = "broken.sdf"});
  for (const sdfc::Diagnostic& d : bad.diagnostics)
    std::printf("diagnostic %s %s:%d:%d %s\n", d.id.c_str(), d.file.c_str(), d.line, d.column, d.message.c_str());

  sdfc::Compiled c = sdfc::compile(kScene, {.name = "sphere.sdf"});
  if (!c.ok()) return fail(c.diagnostics.empty() ? "no scene" : c.diagnostics[0].rendered);
  const sdfc::Scene& scene = *c.scene;

  // The distance at two points, in float and double, then with another radius.
  float pf[6] = {2, 0, 0, 0, 3, 0}, df[2];
  double pd[6] = {2, 0, 0, 0, 3, 0}, dd[2];
  if (auto s = sdfc::evaluate(scene, pf, 2, df); !s.ok()) return fail(s.error);
  if (auto s = sdfc::evaluate(scene, pd, 2, dd); !s.ok()) return fail(s.error);
  std::printf("distance float %.9g %.9g\n", df[0], df[1]);
  std::printf("distance double %.17g %.17g\n", dd[0], dd[1]);
  if (auto s = sdfc::evaluate(scene, pd, 2, dd, {.time = 0, .params = {{"radius", 1.5}}}); !s.ok()) return fail(s.error);
  std::printf("distance radius=1.5 %.17g %.17g\n", dd[0], dd[1]);

  // The shader a host would draw.
  sdfc::Shader sh = sdfc::emit(scene, "gl330");
  if (!sh.ok()) return fail(sh.error);
  std::ofstream(dir + "/sphere.frag") << sh.source;
  std::printf("shader %s %s %zu bytes %zu uniforms\n", sdfc::target_name(sdfc::Target::Gl330), sh.stage.c_str(),
              sh.source.size(), sh.uniforms.size());

  // A small image.
  sdfc::Image img = sdfc::render(scene, {.width = 64, .height = 48, .backend = cpu ? sdfc::Backend::Cpu : sdfc::Backend::Auto});
  if (!img.ok()) return fail(img.error);
  if (!write_ppm(dir + "/sphere.ppm", img)) return fail("cannot write " + dir + "/sphere.ppm");
  std::printf("image %dx%d by %s\n", img.width, img.height, img.backend.c_str());
  return 0;
}
