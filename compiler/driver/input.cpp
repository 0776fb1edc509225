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

std::string identity_of(const struct stat& st) {
  return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
}

// "a folder", "a FIFO", "a device", ... for a file that is not regular.
std::string kind_of(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

ImportedFile not_regular(const struct stat& st) {
  return {.status = ImportedFile::Status::NotRegular, .identity = identity_of(st), .text = {}, .why = kind_of(st)};
}

ImportedFile failed(int err) {
  bool missing = err == ENOENT || err == ENOTDIR;
  return {.status = missing ? ImportedFile::Status::Missing : ImportedFile::Status::Unreadable,
          .identity = {}, .text = {}, .why = std::strerror(err)};
}

}  // namespace

ImportedFile read_import(const std::string& path, size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return failed(errno);
  if (!S_ISREG(st.st_mode)) return not_regular(st);
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return failed(errno);
  ImportedFile f;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    f = ::fstat(fd, &st) == 0 ? not_regular(st) : failed(errno);
  } else if (std::string why; !read_fd(fd, max_bytes, f.text, why)) {
    f = {.status = ImportedFile::Status::Unreadable, .identity = {}, .text = {}, .why = why};
  } else {
    f.status = ImportedFile::Status::Ok;
    f.identity = identity_of(st);
  }
  ::close(fd);
  return f;
}

std::string file_identity(const std::string& path) {
  struct stat st {};
  if (path == "-" || ::stat(path.c_str(), &st) != 0) return {};
  return identity_of(st);
}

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
