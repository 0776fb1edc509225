#include "browser_util.h"

#include <png.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "test_util.h"

namespace fs = std::filesystem;

namespace sdf::test {

std::string chromium_binary() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && access((dir + "/chromium").c_str(), X_OK) == 0) return dir + "/chromium";
  return {};
}

Browser load_in_chromium(const fs::path& page, const std::string& fragment, double timeout_s, BrowserGl gl) {
  fs::path d = fs::temp_directory_path() / ("sdfc_chromium_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  fs::path out = d / "dom.html", err = d / "stderr.txt";
  std::string url = "file://" + fs::absolute(page).string() + "#" + fragment;
  std::string profile = "--user-data-dir=" + (d / "profile").string();
  std::string bin = chromium_binary();
  std::fflush(nullptr);  // else the child writes our buffered output again
  pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
    std::vector<const char*> args = {bin.c_str(), "--headless", "--no-sandbox", "--disable-gpu-sandbox"};
    if (gl == BrowserGl::SwiftShader) args.insert(args.end(), {"--use-angle=swiftshader", "--enable-unsafe-swiftshader"});
    else args.insert(args.end(), {"--use-gl=angle", "--use-angle=gl-egl", "--ignore-gpu-blocklist"});
    args.insert(args.end(), {"--enable-logging=stderr", "--v=0", "--mute-audio", profile.c_str(), "--dump-dom", url.c_str(),
                             nullptr});
    execv(bin.c_str(), const_cast<char* const*>(args.data()));
    _exit(127);
  }
  Browser b;
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s * kSlowdown);
  int status = 0;
  while (pid > 0) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      b.finished = true;
      b.status = status;
      break;
    }
    if (std::chrono::steady_clock::now() > until) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (pid > 0) kill(-pid, SIGKILL);  // its helpers, if any outlived it
  b.dom = read_file(out);
  fs::remove_all(d);
  return b;
}

// The text of <pre id="ID"> (by search: std::regex recurses per character
// and overflows the stack on a frame's base64).
std::string pre_text(const std::string& dom, const std::string& id) {
  size_t at = dom.find("<pre id=\"" + id + "\"");
  if (at == std::string::npos) return {};
  size_t begin = dom.find('>', at) + 1, end = dom.find("</pre>", begin);
  return end == std::string::npos ? std::string() : dom.substr(begin, end - begin);
}

std::vector<uint8_t> base64_decode(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    int v = value(c);
    if (v < 0) continue;
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits));
    }
  }
  return out;
}

}  // namespace sdf::test
