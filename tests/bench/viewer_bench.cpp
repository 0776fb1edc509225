// sdfc_viewer_bench: the browser viewer's frame time. For each example it
// writes the page (`sdfc html`) and loads it in headless Chromium (software
// WebGL2 on SwiftShader, as the tests do) with the timing hook
// `#bench=WxH&frames=N`: the page draws one frame (the shader's compile and
// first draw, first_ms), then N frames, each followed by a one-pixel
// readPixels so the frame is finished, and gives the median, least and
// greatest of those N (performance.now(), ms). Beside it, for the same scene
// and size, `sdfc render --verbose` on this machine's GL (llvmpipe here): the
// median draw time of its frames 2 to 4 (the first holds the compile).
//
//   build/tests/sdfc_viewer_bench [--size WxH] [--frames N] [EXAMPLE...]
//
// Defaults: 640x360, 20 frames, combination soft_shadows arms_bulge
// twisted_column hall. Each page load has a 300 s limit.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

// The command's standard output.
std::string output_of(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  pclose(p);
  return out;
}

std::string pre_text(const std::string& dom, const std::string& id) {
  size_t at = dom.find("<pre id=\"" + id + "\"");
  if (at == std::string::npos) return {};
  size_t begin = dom.find('>', at) + 1, end = dom.find("</pre>", begin);
  return end == std::string::npos ? std::string() : dom.substr(begin, end - begin);
}

// The median of `sdfc render`'s frames 2 to 4 (ms), from its --verbose lines
// "PATH: WxH at t = T in MS ms"; -1 when it gave none.
double render_ms(const std::string& scene, const std::string& size, const std::filesystem::path& dir) {
  std::string cmd = std::string(SDFC_BINARY) + " render " + scene + " --size " + size + " --frames 4 --verbose -o " +
                    (dir / "r%04d.png").string() + " 2>&1";
  std::string log = output_of(cmd);
  std::vector<double> ms;
  for (size_t at = log.find(" at t = "); at != std::string::npos; at = log.find(" at t = ", at + 1)) {
    size_t in = log.find(" in ", at), nl = log.find('\n', at);
    if (in < nl) ms.push_back(std::atof(log.c_str() + in + 4));
  }
  if (ms.size() < 4) return -1;
  std::vector<double> later(ms.begin() + 1, ms.begin() + 4);
  std::sort(later.begin(), later.end());
  return later[1];
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // a line per example as it is measured
  std::string size = "640x360", frames = "20";
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--size" && i + 1 < argc) size = argv[++i];
    else if (a == "--frames" && i + 1 < argc) frames = argv[++i];
    else names.push_back(a);
  }
  if (names.empty()) names = {"combination", "soft_shadows", "arms_bulge", "twisted_column", "hall"};
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("sdfc_viewer_bench_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::printf("%-16s %-14s %s\n", "example", "render (GL) ms", "page in headless Chromium (SwiftShader WebGL2)");
  for (const std::string& name : names) {
    fs::path page = dir / (name + ".html"), profile = dir / ("profile_" + name);
    std::string html = std::string(SDFC_BINARY) + " html " + SDFC_SOURCE_DIR + "/examples/" + name + ".sdf -o " + page.string();
    if (std::system(html.c_str()) != 0) {
      std::printf("%-16s sdfc html failed\n", name.c_str());
      continue;
    }
    std::string cmd = "timeout --kill-after=5 300 chromium --headless --no-sandbox --disable-gpu-sandbox "
                      "--use-angle=swiftshader --enable-unsafe-swiftshader --mute-audio --user-data-dir=" +
                      profile.string() + " --dump-dom 'file://" + page.string() + "#bench=" + size + "&frames=" + frames +
                      "' 2>/dev/null";
    std::string dom = output_of(cmd);
    std::string bench = pre_text(dom, "bench"), errors = pre_text(dom, "errors");
    double gl_ms = render_ms(std::string(SDFC_SOURCE_DIR) + "/examples/" + name + ".sdf", size, dir);
    std::printf("%-16s %-14.1f %s%s%s\n", name.c_str(), gl_ms, bench.empty() ? "no figures" : bench.c_str(),
                errors.empty() ? "" : "  errors: ", errors.c_str());
  }
  fs::remove_all(dir);
  return 0;
}
