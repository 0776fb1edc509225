// Images and cancellation, shared by the GL runtime and the CPU renderer.
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>

namespace sdf {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // top row first
};

// Written by a signal handler, read by a render between tiles (GL) or rows
// (CPU): lock-free atomics only. While a render can stop soon it sets armed;
// it stops when requested is nonzero (a signal number, say).
struct Cancel {
  std::atomic<int> requested{0};
  std::atomic<int> armed{0};
};

}  // namespace sdf
