#include "input.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace sdf {

namespace {

namespace fs = std::filesystem;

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

constexpr const char* kNulInPath = "the path holds a NUL byte";

bool has_nul(const std::string& path) { return path.find('\0') != std::string::npos; }

ImportedFile unreadable(std::string why) {
  return {.status = ImportedFile::Status::Unreadable, .identity = {}, .text = {}, .why = std::move(why)};
}

// Reads fd, opened without blocking, if it is (still) a regular file; closes it.
ImportedFile read_opened(int fd, size_t max_bytes) {
  struct stat st {};
  ImportedFile f;
  if (::fstat(fd, &st) != 0) {
    f = failed(errno);
  } else if (!S_ISREG(st.st_mode)) {
    f = not_regular(st);
  } else if (std::string why; !read_fd(fd, max_bytes, f.text, why)) {
    f = unreadable(why);
  } else {
    f.status = ImportedFile::Status::Ok;
    f.identity = identity_of(st);
  }
  ::close(fd);
  return f;
}

// One step of a confined walk: the opened file, or why not, or the link met.
struct Walk {
  int fd = -1;
  ImportedFile failure = {};
  fs::path link = {};  // not empty: the walk met a link, this path (inside the root) names it
};

// Opens the component name (the path at) of the folder dir, following no
// link: a folder when more follows, else a regular file.
Walk step(int dir, const fs::path& name, const fs::path& at, bool last) {
  struct stat st {};
  if (::fstatat(dir, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) return {.failure = failed(errno)};
  if (S_ISLNK(st.st_mode)) return {.link = at};
  if (!last && !S_ISDIR(st.st_mode)) return {.failure = failed(ENOTDIR)};
  if (last && !S_ISREG(st.st_mode)) return {.failure = not_regular(st)};
  int fd = ::openat(dir, name.c_str(), (last ? O_NONBLOCK : O_DIRECTORY) | O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0 && errno == ELOOP) return {.link = at};  // it became a link since it was looked at
  if (fd < 0) return {.failure = failed(errno)};
  return {.fd = fd};
}

// Opens p (absolute, normal, inside root by name) one component at a time
// from root, following no link.
Walk walk_beneath(const fs::path& root, const fs::path& p) {
  Walk w{.fd = ::open(root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (w.fd < 0) return {.failure = failed(errno)};
  fs::path at = root, rel = p.lexically_relative(root);
  std::vector<fs::path> parts(rel.begin(), rel.end());
  for (size_t i = 0; i < parts.size() && w.fd >= 0; ++i) {
    int dir = w.fd;
    w = step(dir, parts[i], at /= parts[i], i + 1 == parts.size());
    ::close(dir);
  }
  return w;
}

// The reader of confined_import_reader.
class ConfinedReader {
 public:
  // Each root by its links resolved and as named (made absolute and normal):
  // a path inside either is inside it.
  explicit ConfinedReader(const std::vector<std::string>& roots) {
    for (const std::string& r : roots) {
      std::error_code ec;
      fs::path real = has_nul(r) ? fs::path() : fs::canonical(r, ec);
      if (ec || real.empty()) continue;
      roots_.push_back(real);
      fs::path named = fs::absolute(r, ec).lexically_normal();
      if (!named.has_filename()) named = named.parent_path();  // "/a/b/" is "/a/b"
      if (!ec && named != real) roots_.push_back(named);
    }
  }

  ImportedFile operator()(const std::string& path, size_t max_bytes) const {
    if (has_nul(path)) return unreadable(kNulInPath);
    std::error_code ec;
    fs::path p = fs::absolute(path, ec).lexically_normal();
    if (ec) return unreadable(ec.message());
    for (int hop = 0; hop < kMaxLinks; ++hop) {
      const fs::path* root = root_of(p);
      if (!root) return {.status = ImportedFile::Status::Outside, .identity = {}, .text = {}, .why = kOutside};
      Walk w = walk_beneath(*root, p);
      if (w.fd >= 0) return read_opened(w.fd, max_bytes);
      if (w.link.empty()) return w.failure;
      fs::path target = fs::canonical(w.link, ec);  // the link's target, its own links resolved
      if (ec) return failed(ec.value());
      fs::path rest = p.lexically_relative(w.link);
      p = rest == "." ? target : (target / rest).lexically_normal();
    }
    return failed(ELOOP);
  }

 private:
  static constexpr int kMaxLinks = 40;  // as the system's own limit on links in one path
  static constexpr const char* kOutside = "it leads outside the folders this compilation may import from";

  // The root p is inside of by name (p absolute and normal), or null.
  const fs::path* root_of(const fs::path& p) const {
    for (const fs::path& r : roots_)
      if (std::mismatch(r.begin(), r.end(), p.begin(), p.end()).first == r.end()) return &r;
    return nullptr;
  }

  std::vector<fs::path> roots_;  // absolute, normal, links resolved
};

}  // namespace

ImportedFile read_import(const std::string& path, size_t max_bytes) {
  if (has_nul(path)) return unreadable(kNulInPath);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return failed(errno);
  if (!S_ISREG(st.st_mode)) return not_regular(st);
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return failed(errno);
  return read_opened(fd, max_bytes);
}

ImportReader confined_import_reader(const std::vector<std::string>& roots) { return ConfinedReader(roots); }

std::string file_identity(const std::string& path) {
  struct stat st {};
  if (path == "-" || ::stat(path.c_str(), &st) != 0) return {};
  return identity_of(st);
}

bool read_input(const std::string& path, size_t max_bytes, std::string& out, std::string& why) {
  if (path == "-") return read_fd(0, max_bytes, out, why);
  if (has_nul(path)) {
    why = kNulInPath;
    return false;
  }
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
