// Input: a path ("-" for standard input) -> at most a bounded number of bytes.
//
// Reads files, pipes and devices alike, in chunks, and stops one byte past
// the limit, so an endless or huge input (/dev/zero, `yes |`) costs at most
// max_bytes + 1 bytes of memory and ends at once. The caller decides what an
// input over its limit means (the compiler reports E0002 for a scene).
#pragma once
#include <cstddef>
#include <string>

namespace sdf {

// The limit on a points file (--points): millions of points (a line of three
// numbers takes 6 to 60 bytes); the parsed points take about as much again.
inline constexpr size_t kMaxPointsBytes = size_t{64} << 20;  // 64 MiB

// Reads path into out. On success out holds the whole input, or, when the
// input is longer than max_bytes, its first max_bytes + 1 bytes (test
// out.size() > max_bytes). On failure (cannot open, read error) returns false
// with why set to the system's reason.
bool read_input(const std::string& path, size_t max_bytes, std::string& out, std::string& why);

}  // namespace sdf
