// Where sdfc's outputs go, and how they get there without damage. Takes an
// output path (or "-" for standard output), opened before any work; gives an
// Output that takes bytes and, on commit(), puts them in place. The rules:
//
// - A regular file, or a path that does not exist yet, is written to a new
//   temporary file in the same directory, named ".NAME.sdfc-XXXXXXXX.tmp"
//   with eight random characters from [A-Za-z0-9] (NAME cut short where the
//   name would be too long) and created 0600 with O_CREAT|O_EXCL|O_NOFOLLOW, so a
//   link planted at any name the scheme can produce is never followed (the
//   name is drawn again). commit() fsyncs it, gives it the old file's
//   permission bits (and, as root, its owner and group) or 0666 & ~umask for
//   a new file, and renames it over the target.
// - A symbolic link is followed to its final target, which is replaced as
//   above (a dangling link: its target is created); the link stays a link.
//   A link owned by another user in a sticky world-writable folder (a link
//   planted in /tmp) is refused, whatever fs.protected_symlinks says.
// - A character device, a FIFO or a socket, and "-" (standard output), is
//   opened and written directly: no temporary file, no rename.
//   `-o /dev/null` leaves /dev/null a device; `-o /dev/full` fails with
//   ENOSPC. A directory or a block device is refused.
// - The temporary file is made by open_output(), before the caller's work, so
//   an unwritable directory is found at once. It is removed by ~Output when
//   not committed, and by remove_temp_files_now() (async-signal-safe) from a
//   signal handler. A SIGKILL can still leave one: the first open_output()
//   in a directory (once per process) removes the files of the scheme there
//   that are regular, owned by this user, older than an hour and not locked
//   by a live writer (each Output holds an flock on its temporary file).
#pragma once
#include <ctime>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sdf {

// The random part of a temporary name; tests inject a predictable one.
using TempNames = std::function<std::string()>;
std::string random_temp_suffix();  // 8 characters of [A-Za-z0-9], from getrandom

class Output {
 public:
  ~Output();
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  // Appends bytes; false (and why()) on an error such as ENOSPC.
  bool write(std::string_view bytes);
  // Puts the bytes in place (see the header's rules); false and why() on error.
  bool commit();
  const std::string& why() const { return why_; }
  // The temporary file's path; empty for a direct output.
  const std::string& temp_path() const { return temp_path_; }

 private:
  friend std::unique_ptr<Output> open_output(const std::string&, std::string&, const TempNames&);
  Output() = default;
  bool fail(const char* what);
  bool create_temp(const std::string& target, const TempNames& names);
  bool create_temp_file(const TempNames& names);
  bool finish_replace();

  int fd_ = -1, dir_fd_ = -1, slot_ = -1;
  bool is_stdout_ = false, committed_ = false;
  std::string target_name_, temp_name_, temp_path_, why_;
};

// Opens path for writing by the rules above; nullptr and why on failure (the
// directory is missing or unwritable, the path is a directory...).
std::unique_ptr<Output> open_output(const std::string& path, std::string& why,
                                    const TempNames& names = random_temp_suffix);

// A set of files that appears whole or not at all (sdfc tradeoff's tables,
// images and plots). The files are written into a new folder beside the
// target folder, named by the scheme above (temp_name of the target's name)
// and created 0700; the target is not touched until commit(), which renames
// the folder to the target when the target does not exist, and otherwise
// renames each file into the target (replacing a file of the same name; a
// link there is replaced, never followed) with SIGINT, SIGTERM and SIGHUP
// held, so a signal cannot stop it half way. remove_on_commit() names target
// files that the new set leaves out and that must not outlive it (an old plot
// beside new tables). The folder and what is in it are removed by
// ~StagedFolder when not committed, and by remove_temp_files_now().
class StagedFolder {
 public:
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  // The folder to write the files in.
  const std::string& path() const { return path_; }
  void remove_on_commit(std::string name) { dropped_.push_back(std::move(name)); }
  // Puts the set in place; false and why() on error.
  bool commit();
  const std::string& why() const { return why_; }

 private:
  friend std::unique_ptr<StagedFolder> open_staged_folder(const std::string&, std::string&, const TempNames&);
  StagedFolder() = default;
  bool fail(const char* what);
  bool move_files_into(int target_fd);
  void remove_now();

  int parent_fd_ = -1;
  bool committed_ = false;
  std::string target_, name_, path_, why_;
  std::vector<std::string> dropped_;
};

// Makes the staged folder for target (a folder that may not exist yet; its
// parent must); nullptr and why on failure (the parent is missing or
// unwritable, target is not a folder). One staged folder at a time.
std::unique_ptr<StagedFolder> open_staged_folder(const std::string& target, std::string& why,
                                                 const TempNames& names = random_temp_suffix);

// Whether writing output would write over input: output names an existing
// regular file that is input (the same device and inode, links followed), or
// the two are the same path. "-" is never a file.
bool names_same_file(const std::string& input, const std::string& output);

// The scheme: temp_name("out.png", "AbCd1234") is ".out.png.sdfc-AbCd1234.tmp".
std::string temp_name(std::string_view name, std::string_view suffix);
bool is_temp_name(std::string_view name);

// Removes the temporary files of the scheme in the directory dir_fd that are
// regular files owned by this user, last modified before cutoff, and not
// locked by a live writer; never follows a link. Returns how many it removed.
int remove_stale_temp_files(int dir_fd, std::time_t cutoff);

// Unlinks every live Output's temporary file. Async-signal-safe: for a signal
// handler that then calls _exit.
void remove_temp_files_now();

}  // namespace sdf
