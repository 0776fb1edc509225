// Headless Chromium for the tests that load a real page (viewer_test.cpp,
// targets_test.cpp): the page is loaded from a file, its DOM dumped when it
// has loaded, and only what the page itself wrote there is read (never the
// browser's own log lines: they say what Chromium likes, not what the page
// did). Plus the decoders those pages' results need.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "image.h"

#include "test_util.h"

namespace sdf::test {

struct Browser {
  bool finished = false;  // exited within the time limit
  int status = -1;        // its exit status (waitpid's), when it finished
  std::string dom;        // the page's DOM after load
};

// How Chromium draws WebGL: SwiftShader (its own software renderer, as the
// viewer tests run it), or ANGLE on the system's GL (Mesa's llvmpipe here:
// the very rasteriser sdfc render uses), through EGL (--use-angle=gl-egl:
// plain "gl" finds no context in headless Chromium).
enum class BrowserGl { SwiftShader, MesaGl };

// The chromium on PATH, or "" when there is none.
std::string chromium_binary();

// Loads page#fragment in headless Chromium with a fresh profile and dumps
// its DOM; the process group is killed after timeout_s (times kSlowdown).
Browser load_in_chromium(const std::filesystem::path& page, const std::string& fragment, double timeout_s = 90,
                         BrowserGl gl = BrowserGl::SwiftShader);

// The text of <pre id="ID"> in a dumped DOM, "" when there is none.
std::string pre_text(const std::string& dom, const std::string& id);

std::vector<uint8_t> base64_decode(const std::string& text);


}  // namespace sdf::test
