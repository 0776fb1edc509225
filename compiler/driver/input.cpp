#include "input.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace sdf {

namespace {

// Reads fd in chunks until the end or until max_bytes + 1 bytes are in.
bool read_fd(int fd, size_t max_bytes, std::string& out, std::string& why) {
  struct stat st {};
  out.clear();
  // a regular file's size is only a hint (it may change under us)
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
    out.reserve(std::min(static_cast<size_t>(st.st_size), max_bytes) + 1);
  constexpr size_t kChunk = 1 << 16;
  while (out.size() <= max_bytes) {
    size_t want = std::min(kChunk, max_bytes + 1 - out.size());
    size_t at = out.size();
    out.resize(at + want);
    ssize_t n = ::read(fd, out.data() + at, want);
    out.resize(at + static_cast<size_t>(std::max<ssize_t>(n, 0)));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      why = std::strerror(errno);
      return false;
    }
    if (n == 0) break;  // the end of the input
  }
  return true;
}

}  // namespace

bool read_input(const std::string& path, size_t max_bytes, std::string& out, std::string& why) {
  if (path == "-") return read_fd(0, max_bytes, out, why);
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    why = std::strerror(errno);
    return false;
  }
  bool ok = read_fd(fd, max_bytes, out, why);
  ::close(fd);
  return ok;
}

}  // namespace sdf
