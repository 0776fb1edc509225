#include "output.h"

#include <dirent.h>
#include <pthread.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

namespace sdf {
namespace {

constexpr std::string_view kMark = ".sdfc-", kTail = ".tmp";
constexpr size_t kRandom = 8, kNameMax = 255;
constexpr int kAttempts = 64;           // fresh names tried before giving up
constexpr std::time_t kStaleAge = 3600;  // seconds

// The live temporary files, for the signal handler: a slot is read only
// while `used` is 1, and written only while it is 2 (being filled) or 0.
struct Slot {
  std::atomic<int> used{0};
  int dir_fd = -1;
  char name[kNameMax + 1] = {};
};
constexpr int kSlots = 8;  // outputs open at once (a render holds one)
Slot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slots");

int take_slot(int dir_fd, const std::string& name) {
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].used.compare_exchange_strong(expected, 2)) continue;
    g_slots[i].dir_fd = dir_fd;
    std::memcpy(g_slots[i].name, name.c_str(), name.size() + 1);
    g_slots[i].used.store(1);
    return i;
  }
  return -1;
}

// Whether this process has not yet opened an output in the directory: an
// animation of N frames sweeps its directory once, not N times.
bool first_visit(int dir_fd) {
  static std::vector<std::pair<dev_t, ino_t>> seen;
  struct stat st;
  if (::fstat(dir_fd, &st) != 0) return false;
  std::pair<dev_t, ino_t> id{st.st_dev, st.st_ino};
  if (std::find(seen.begin(), seen.end(), id) != seen.end()) return false;
  seen.push_back(id);
  return true;
}

bool is_alnum(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

std::string dir_of(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

constexpr int kMaxHops = 40;  // as the kernel's limit on links followed

// Where the link at path points, a relative target taken from the link's
// folder; empty when it cannot be read.
std::string link_target(const std::string& path) {
  char to[PATH_MAX];
  ssize_t n = ::readlink(path.c_str(), to, sizeof to);
  if (n <= 0 || static_cast<size_t>(n) == sizeof to) return {};
  std::string target(to, static_cast<size_t>(n));
  return target[0] == '/' ? target : dir_of(path) + "/" + target;
}

// The last link of a chain whose end does not exist yet (a dangling link):
// the path to create.
std::string follow_dangling(std::string path) {
  struct stat st;
  for (int hops = 0; hops < kMaxHops && ::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode); ++hops) {
    std::string next = link_target(path);
    if (next.empty()) break;
    path = std::move(next);
  }
  return path;
}

// A link planted by another user in a sticky world-writable folder (/tmp) is
// the classic way to make root write somewhere else; the kernel refuses to
// follow one when fs.protected_symlinks is 1, which is not everywhere (it is
// 0 on these machines). sdfc refuses it whatever the setting: every link of
// the chain at path is checked.
bool planted_link(std::string path) {
  struct stat link, dir;
  for (int hops = 0; hops < kMaxHops && ::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode); ++hops) {
    if (::stat(dir_of(path).c_str(), &dir) == 0 && (dir.st_mode & S_ISVTX) && (dir.st_mode & S_IWOTH) &&
        link.st_uid != ::geteuid() && link.st_uid != dir.st_uid)
      return true;
    path = link_target(path);
    if (path.empty()) break;
  }
  return false;
}

int connect_unix(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path) {
    errno = ENAMETOOLONG;
    return -1;
  }
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

// A device, FIFO or socket: standard output itself when path names it (a
// socket cannot be reopened by name), else the path opened for writing.
int open_direct(const std::string& path, const struct stat& st) {
  struct stat out;
  if (::fstat(1, &out) == 0 && out.st_dev == st.st_dev && out.st_ino == st.st_ino) return ::fcntl(1, F_DUPFD_CLOEXEC, 3);
  if (S_ISSOCK(st.st_mode)) return connect_unix(path);
  return ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
}

}  // namespace

std::string random_temp_suffix() {
  static constexpr char kAlphabet[] = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz";
  unsigned char bytes[kRandom];
  if (::getrandom(bytes, sizeof bytes, 0) != static_cast<ssize_t>(sizeof bytes)) {
    std::random_device rd;
    for (unsigned char& b : bytes) b = static_cast<unsigned char>(rd());
  }
  std::string s;
  for (unsigned char b : bytes) s += kAlphabet[b % 62];
  return s;
}

std::string temp_name(std::string_view name, std::string_view suffix) {
  size_t room = kNameMax - 1 - kMark.size() - kRandom - kTail.size();
  std::string out = ".";
  out += name.substr(0, room);
  out += kMark;
  out += suffix;
  out += kTail;
  return out;
}

bool is_temp_name(std::string_view n) {
  size_t fixed = 1 + kMark.size() + kRandom + kTail.size();
  if (n.size() <= fixed || n.size() > kNameMax || n[0] != '.' || !n.ends_with(kTail)) return false;
  std::string_view random = n.substr(n.size() - kTail.size() - kRandom, kRandom);
  for (char c : random)
    if (!is_alnum(c)) return false;
  return n.substr(n.size() - kTail.size() - kRandom - kMark.size(), kMark.size()) == kMark;
}

int remove_stale_temp_files(int dir_fd, std::time_t cutoff) {
  int list_fd = ::openat(dir_fd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  DIR* dir = list_fd < 0 ? nullptr : ::fdopendir(list_fd);
  if (!dir) {
    if (list_fd >= 0) ::close(list_fd);
    return 0;
  }
  int removed = 0;
  while (const dirent* e = ::readdir(dir)) {
    struct stat st, held;
    if (!is_temp_name(e->d_name) || ::fstatat(dir_fd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0) continue;
    if (!S_ISREG(st.st_mode) || st.st_uid != ::geteuid() || st.st_mtime >= cutoff) continue;
    // A live sdfc holds a lock on its temporary file however old it is.
    int fd = ::openat(dir_fd, e->d_name, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) continue;
    bool same = ::fstat(fd, &held) == 0 && held.st_dev == st.st_dev && held.st_ino == st.st_ino;
    if (same && ::flock(fd, LOCK_EX | LOCK_NB) == 0 && ::unlinkat(dir_fd, e->d_name, 0) == 0) ++removed;
    ::close(fd);
  }
  ::closedir(dir);
  return removed;
}

// The staged folder, for the signal handler (as a Slot).
Slot g_staged;

// Removes the files in the folder `name` of parent_fd (it holds no folders),
// then the folder; never follows a link. Async-signal-safe: openat,
// getdents64, lseek, unlinkat and close only. Scans again until a pass
// removes nothing (entries removed during a scan may hide others from it).
void remove_folder_now(int parent_fd, const char* name) {
  int fd = ::openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  for (bool removed = fd >= 0; removed;) {
    removed = false;
    alignas(8) char buf[4096];
    ::lseek(fd, 0, SEEK_SET);
    for (ssize_t n; (n = ::getdents64(fd, buf, sizeof buf)) > 0;)
      for (ssize_t at = 0; at < n; at += reinterpret_cast<struct dirent64*>(buf + at)->d_reclen) {
        const char* entry = reinterpret_cast<struct dirent64*>(buf + at)->d_name;
        if (std::strcmp(entry, ".") != 0 && std::strcmp(entry, "..") != 0) removed |= ::unlinkat(fd, entry, 0) == 0;
      }
  }
  if (fd >= 0) ::close(fd);
  ::unlinkat(parent_fd, name, AT_REMOVEDIR);
}

void remove_temp_files_now() {
  for (Slot& s : g_slots)
    if (s.used.load() == 1) ::unlinkat(s.dir_fd, s.name, 0);
  if (g_staged.used.load() == 1) remove_folder_now(g_staged.dir_fd, g_staged.name);
}

// ---- StagedFolder

std::unique_ptr<StagedFolder> open_staged_folder(const std::string& target, std::string& why, const TempNames& names) {
  std::unique_ptr<StagedFolder> f(new StagedFolder());
  f->target_ = target;
  while (f->target_.size() > 1 && f->target_.back() == '/') f->target_.pop_back();
  if (base_of(f->target_) == "." || base_of(f->target_) == "..") {  // -o . : the folder by its own name
    char resolved[PATH_MAX];
    if (::realpath(f->target_.c_str(), resolved)) f->target_ = resolved;
  }
  std::string base = base_of(f->target_), dir = dir_of(f->target_);
  struct stat st;
  if (base.empty() || base == "." || base == "..") return why = "'" + target + "' does not name a folder of its own", nullptr;
  if (::stat(f->target_.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) return why = "it is not a folder", nullptr;
  f->parent_fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (f->parent_fd_ < 0) return why = std::strerror(errno), nullptr;
  int expected = 0;
  if (!g_staged.used.compare_exchange_strong(expected, 2)) return why = "another staged folder is open", nullptr;
  for (int i = 0; i < kAttempts && f->name_.empty(); ++i) {
    std::string name = temp_name(base, names());
    if (::mkdirat(f->parent_fd_, name.c_str(), 0700) == 0) f->name_ = name;
    else if (errno != EEXIST) break;
  }
  if (f->name_.empty()) {
    why = std::strerror(errno);
    g_staged.used.store(0);
    return nullptr;
  }
  g_staged.dir_fd = f->parent_fd_;
  std::memcpy(g_staged.name, f->name_.c_str(), f->name_.size() + 1);
  g_staged.used.store(1);
  f->path_ = dir + "/" + f->name_;
  return f;
}

StagedFolder::~StagedFolder() {
  if (!name_.empty() && !committed_) remove_now();
  if (parent_fd_ >= 0) ::close(parent_fd_);
}

void StagedFolder::remove_now() {
  g_staged.used.store(0);
  remove_folder_now(parent_fd_, name_.c_str());
}

bool StagedFolder::fail(const char* what) {
  why_ = what ? what : std::strerror(errno);
  return false;
}

// Each file of the staged folder renamed into target_fd, then the dropped
// names removed there, then the (empty) staged folder.
bool StagedFolder::move_files_into(int target_fd) {
  DIR* d = ::fdopendir(::openat(parent_fd_, name_.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
  if (!d) return fail(nullptr);
  std::vector<std::string> files;
  while (struct dirent* e = ::readdir(d))
    if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) files.push_back(e->d_name);
  std::sort(files.begin(), files.end());
  int staged_fd = ::dirfd(d);
  bool ok = true;
  for (const std::string& f : files) ok = ok && ::renameat(staged_fd, f.c_str(), target_fd, f.c_str()) == 0;
  if (!ok) fail(nullptr);
  ::closedir(d);
  for (const std::string& n : dropped_)
    if (ok && std::find(files.begin(), files.end(), n) == files.end()) ::unlinkat(target_fd, n.c_str(), 0);
  ::fsync(target_fd);
  return ok;
}

bool StagedFolder::commit() {
  sigset_t hold, old;
  sigemptyset(&hold);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&hold, sig);
  ::pthread_sigmask(SIG_BLOCK, &hold, &old);
  std::string base = base_of(target_);
  bool ok = true;
  if (::renameat2(parent_fd_, name_.c_str(), parent_fd_, base.c_str(), RENAME_NOREPLACE) == 0) {
    g_staged.used.store(0);
    ::fsync(parent_fd_);
  } else if (errno != EEXIST && errno != ENOTEMPTY) {
    ok = fail(nullptr);
  } else {
    int target_fd = ::openat(parent_fd_, base.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    ok = target_fd >= 0 ? move_files_into(target_fd) : fail(nullptr);
    if (target_fd >= 0) ::close(target_fd);
    if (ok) remove_now();
  }
  committed_ = ok;
  ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

bool names_same_file(const std::string& input, const std::string& output) {
  if (input == "-" || output == "-" || input.empty() || output.empty()) return false;
  if (input == output) return true;
  struct stat in, out;
  return ::stat(input.c_str(), &in) == 0 && ::stat(output.c_str(), &out) == 0 && S_ISREG(out.st_mode) &&
         in.st_dev == out.st_dev && in.st_ino == out.st_ino;
}

std::unique_ptr<Output> open_output(const std::string& path, std::string& why, const TempNames& names) {
  std::unique_ptr<Output> out(new Output());
  if (path == "-") {
    out->fd_ = 1;
    out->is_stdout_ = true;
    return out;
  }
  struct stat st;
  bool made = false;
  if (planted_link(path)) {
    why = "it is a symbolic link owned by another user in a sticky world-writable folder: sdfc does not follow "
          "such a link (as the kernel's fs.protected_symlinks would not)";
    return nullptr;
  }
  if (::stat(path.c_str(), &st) != 0) {
    if (errno != ENOENT) return why = std::strerror(errno), nullptr;
    made = out->create_temp(follow_dangling(path), names);
  } else if (S_ISDIR(st.st_mode)) {
    out->why_ = "it is a directory";
  } else if (S_ISBLK(st.st_mode)) {
    out->why_ = "it is a block device (sdfc writes files, character devices, FIFOs and sockets)";
  } else if (S_ISREG(st.st_mode)) {
    char real[PATH_MAX];
    made = ::realpath(path.c_str(), real) ? out->create_temp(real, names) : out->fail(nullptr);
  } else {
    out->fd_ = open_direct(path, st);
    made = out->fd_ >= 0 || out->fail(nullptr);
  }
  if (!made) return why = out->why_, nullptr;
  return out;
}

// The temporary file beside target, created 0600 and given the old file's
// owner and permission bits (or, for a new file, 0666 & ~umask) before a byte
// is written: never readable by more users than the result will be.
bool Output::create_temp(const std::string& target, const TempNames& names) {
  std::string dir = dir_of(target);
  target_name_ = base_of(target);
  if (target_name_.empty()) return fail("no file name");
  dir_fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd_ < 0) return fail(nullptr);
  if (first_visit(dir_fd_)) remove_stale_temp_files(dir_fd_, std::time(nullptr) - kStaleAge);
  if (!create_temp_file(names)) return false;
  temp_path_ = dir + "/" + temp_name_;
  ::flock(fd_, LOCK_EX);  // see remove_stale_temp_files
  struct stat old;
  mode_t mode = 0;
  if (::fstatat(dir_fd_, target_name_.c_str(), &old, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(old.st_mode)) {
    if (::geteuid() == 0) (void)::fchown(fd_, old.st_uid, old.st_gid);
    mode = old.st_mode & 0777;
  } else {
    mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  return ::fchmod(fd_, mode) == 0 || fail(nullptr);
}

// O_EXCL never follows a link: a name that exists, as anything, is drawn
// again. Signals wait while the file is made and recorded, so a handler never
// sees one without the other.
bool Output::create_temp_file(const TempNames& names) {
  sigset_t block, old;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
  ::pthread_sigmask(SIG_BLOCK, &block, &old);
  for (int attempt = 0; attempt < kAttempts && fd_ < 0; ++attempt) {
    temp_name_ = temp_name(target_name_, names());
    fd_ = ::openat(dir_fd_, temp_name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  int err = errno;
  if (fd_ >= 0) slot_ = take_slot(dir_fd_, temp_name_);
  ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (fd_ < 0) {
    errno = err;
    return fail(err == EEXIST ? "no free temporary file name" : nullptr);
  }
  return slot_ >= 0 || fail("too many outputs open at once");
}

Output::~Output() {
  // unlinked before the slot is given up: a signal in between unlinks nothing
  if (dir_fd_ >= 0 && fd_ >= 0 && !committed_) ::unlinkat(dir_fd_, temp_name_.c_str(), 0);
  if (slot_ >= 0) g_slots[slot_].used.store(0);
  if (fd_ >= 0 && !is_stdout_) ::close(fd_);
  if (dir_fd_ >= 0) ::close(dir_fd_);
}

bool Output::fail(const char* what) {
  why_ = what ? what : std::strerror(errno);
  return false;
}

bool Output::write(std::string_view bytes) {
  if (is_stdout_) std::fflush(stdout);
  while (!bytes.empty()) {
    ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return fail(n == 0 ? "nothing was written" : nullptr);
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

bool Output::commit() {
  if (dir_fd_ < 0) {
    committed_ = true;
    return true;
  }
  return finish_replace();
}

bool Output::finish_replace() {
  if (::fsync(fd_) != 0) return fail(nullptr);
  if (::renameat(dir_fd_, temp_name_.c_str(), dir_fd_, target_name_.c_str()) != 0) return fail(nullptr);
  committed_ = true;
  (void)::fsync(dir_fd_);  // the rename itself made durable, where the file system allows
  return true;
}

}  // namespace sdf
