// The output module (driver/output.h) and the driver's use of it:
// safe replacement of files, direct writes to devices, FIFOs, sockets and
// standard output, temporary files that never follow a planted link and never
// outlive the run, and signals that stop a render and leave the old output.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <filesystem>
#include <thread>

#include "output.h"
#include "test_util.h"

namespace sdf::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Runs a shell script; its exit status.
int sh(const std::string& script) {
  int status = std::system(script.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

mode_t mode_of(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? st.st_mode & 07777 : 0;
}

void set_age(const std::string& path, int seconds, bool link = false) {
  timespec t[2];
  t[0].tv_sec = t[1].tv_sec = std::time(nullptr) - seconds;
  t[0].tv_nsec = t[1].tv_nsec = 0;
  ASSERT_EQ(::utimensat(AT_FDCWD, path.c_str(), t, link ? AT_SYMLINK_NOFOLLOW : 0), 0) << path;
}

// A name source that yields the given names in turn, then the last forever.
TempNames scripted(std::vector<std::string> names) {
  auto i = std::make_shared<size_t>(0);
  return [names, i] { return names[std::min((*i)++, names.size() - 1)]; };
}

bool write_through(const std::string& path, const std::string& text, std::string& why, const TempNames& names = random_temp_suffix) {
  auto out = open_output(path, why, names);
  if (!out) return false;
  bool ok = out->write(text) && out->commit();
  if (!ok) why = out->why();
  return ok;
}

bool is_png(const std::string& b) {
  return b.size() > 33 && b.compare(1, 3, "PNG") == 0 && b.compare(b.size() - 8, 4, "IEND") == 0;
}

std::string example(const std::string& name) { return source_dir() + "/examples/" + name; }

TEST(OutputModule, TempNamesFollowOneSchemeExactly) {
  EXPECT_EQ(temp_name("out.png", "AbCd1234"), ".out.png.sdfc-AbCd1234.tmp");
  EXPECT_TRUE(is_temp_name(".out.png.sdfc-AbCd1234.tmp"));
  EXPECT_FALSE(is_temp_name(".out.png.sdfc-1234.tmp"));       // the old PID scheme
  EXPECT_FALSE(is_temp_name(".out.png.sdfc-AbCd12-4.tmp"));   // not [A-Za-z0-9]
  EXPECT_FALSE(is_temp_name("out.png.sdfc-AbCd1234.tmp"));    // no leading dot
  EXPECT_FALSE(is_temp_name(".sdfc-AbCd1234.tmp"));           // no NAME
  EXPECT_FALSE(is_temp_name(".out.png.sdfc-AbCd1234.tmp~"));
  std::string longest = temp_name(std::string(255, 'x'), "AbCd1234");  // NAME cut to fit NAME_MAX
  EXPECT_EQ(longest.size(), 255u);
  EXPECT_TRUE(is_temp_name(longest));
  std::string a = random_temp_suffix(), b = random_temp_suffix();
  EXPECT_EQ(a.size(), 8u);
  EXPECT_NE(a, b);
  EXPECT_TRUE(is_temp_name(temp_name("x", a)));
}

// Links planted at the first names the scheme draws are never followed: not
// to an existing file, not to a file a follow would create; the name is drawn
// again.
TEST(OutputModule, PlantedLinksAtTempNamesAreNeverFollowed) {
  TempDir dir("links");
  write_file(dir / "victim", "precious");
  fs::create_symlink(dir / "victim", dir / temp_name("out.png", "AAAAAAAA"));
  fs::create_symlink(dir / "created_by_a_follow", dir / temp_name("out.png", "BBBBBBBB"));
  std::string why;
  auto out = open_output(dir / "out.png", why, scripted({"AAAAAAAA", "BBBBBBBB", "CCCCCCCC"}));
  ASSERT_TRUE(out) << why;
  EXPECT_EQ(out->temp_path(), dir / temp_name("out.png", "CCCCCCCC"));
  ASSERT_TRUE(out->write("new") && out->commit()) << out->why();
  EXPECT_EQ(read_file(dir / "out.png"), "new");
  EXPECT_EQ(read_file(dir / "victim"), "precious");
  EXPECT_FALSE(fs::exists(dir / "created_by_a_follow"));
  EXPECT_TRUE(fs::is_symlink(dir / temp_name("out.png", "AAAAAAAA")));
  // every name taken: a clear failure, nothing written anywhere
  EXPECT_FALSE(write_through(dir / "out.png", "newer", why, scripted({"AAAAAAAA"})));
  EXPECT_NE(why.find("no free temporary file name"), std::string::npos) << why;
  EXPECT_EQ(read_file(dir / "out.png"), "new");
  EXPECT_EQ(read_file(dir / "victim"), "precious");
}

TEST(OutputModule, ModeIsKeptAndNewFilesFollowTheUmask) {
  TempDir dir("mode");
  write_file(dir / "secret.txt", "old");
  ::chmod((dir / "secret.txt").c_str(), 0600);
  std::string why;
  ASSERT_TRUE(write_through(dir / "secret.txt", "new", why)) << why;
  EXPECT_EQ(mode_of(dir / "secret.txt"), 0600u);
  mode_t mask = ::umask(027);
  ASSERT_TRUE(write_through(dir / "fresh.txt", "new", why)) << why;
  ::umask(mask);
  EXPECT_EQ(mode_of(dir / "fresh.txt"), 0640u);
}

TEST(OutputModule, ALinkIsFollowedAndItsTargetReplaced) {
  TempDir dir("symlink");
  fs::create_directories(dir.path / "real");
  write_file(dir / "real/target.txt", "old");
  fs::create_symlink("real/target.txt", dir / "link");  // relative to the link's folder
  fs::create_symlink("real/new.txt", dir / "dangling");
  std::string why;
  ASSERT_TRUE(write_through(dir / "link", "new", why)) << why;
  ASSERT_TRUE(write_through(dir / "dangling", "created", why)) << why;
  EXPECT_TRUE(fs::is_symlink(dir / "link"));
  EXPECT_TRUE(fs::is_symlink(dir / "dangling"));
  EXPECT_EQ(read_file(dir / "real/target.txt"), "new");
  EXPECT_EQ(read_file(dir / "real/new.txt"), "created");
  EXPECT_EQ(names_in(dir.path / "real"), (std::vector<std::string>{"new.txt", "target.txt"}));
}

TEST(OutputModule, AnUncommittedOutputLeavesTheOldFileAndNoTemp) {
  TempDir dir("abandon");
  write_file(dir / "out.txt", "old");
  std::string why;
  {
    auto out = open_output(dir / "out.txt", why);
    ASSERT_TRUE(out) << why;
    EXPECT_TRUE(fs::exists(out->temp_path()));  // made up front: the directory is writable
    ASSERT_TRUE(out->write("half"));
  }
  EXPECT_EQ(read_file(dir / "out.txt"), "old");
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"out.txt"});
  EXPECT_FALSE(write_through(dir.path.string(), "x", why));
  EXPECT_NE(why.find("directory"), std::string::npos) << why;
  EXPECT_FALSE(write_through(dir / "out.txt/under_a_file", "x", why));  // ENOTDIR
}

// Only an old, regular, own, unlocked file of the exact scheme is removed.
TEST(OutputModule, StaleTempFilesAreRemovedFreshAndForeignOnesKept) {
  TempDir dir("stale");
  std::string old_one = dir / temp_name("a.png", "Old00001"), fresh = dir / temp_name("a.png", "Fresh001");
  std::string locked = dir / temp_name("b.png", "Locked01"), other = dir / ".a.png.sdfc-4242.tmp";
  std::string link = dir / temp_name("c.png", "Link0001");
  for (const std::string& p : {old_one, fresh, locked, other}) write_file(p, "x");
  write_file(dir / "victim", "precious");
  fs::create_symlink(dir / "victim", link);
  for (const std::string& p : {old_one, locked, other}) set_age(p, 7200);
  set_age(link, 7200, true);
  int held = ::open(locked.c_str(), O_RDONLY | O_CLOEXEC);  // a live writer
  ASSERT_EQ(::flock(held, LOCK_EX), 0);
  int dir_fd = ::open(dir.path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  EXPECT_EQ(remove_stale_temp_files(dir_fd, std::time(nullptr) - 3600), 1);
  ::close(dir_fd);
  ::close(held);
  EXPECT_FALSE(fs::exists(old_one));
  for (const std::string& p : {fresh, locked, other, dir / "victim"}) EXPECT_TRUE(fs::exists(p)) << p;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_file(dir / "victim"), "precious");
}

// A staged folder: nothing of the set in the target until commit(); then the
// whole set, into a new folder by one rename or into an old one file by file
// (files the set leaves out and names to drop removed, others kept).
TEST(OutputModule, AStagedFolderAppearsWholeOrNotAtAll) {
  TempDir dir("staged");
  std::string why;
  {
    auto f = open_staged_folder(dir / "new", why, scripted({"AAAAAAAA"}));
    ASSERT_TRUE(f) << why;
    EXPECT_EQ(f->path(), dir / temp_name("new", "AAAAAAAA"));
    write_file(f->path() + "/a.csv", "1");
    EXPECT_FALSE(fs::exists(dir / "new"));
    ASSERT_TRUE(f->commit()) << f->why();
  }
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"new"});
  EXPECT_EQ(read_file(dir / "new/a.csv"), "1");
  write_file(dir / "new/plot.png", "old plot");
  write_file(dir / "new/mine.txt", "the user's");
  {
    auto f = open_staged_folder(dir / "new/", why);
    ASSERT_TRUE(f) << why;
    write_file(f->path() + "/a.csv", "2");
    f->remove_on_commit("plot.png");
    EXPECT_EQ(read_file(dir / "new/a.csv"), "1");
    ASSERT_TRUE(f->commit()) << f->why();
  }
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"new"}) << "the staged folder is gone";
  EXPECT_EQ(names_in(dir.path / "new"), (std::vector<std::string>{"a.csv", "mine.txt"}));
  EXPECT_EQ(read_file(dir / "new/a.csv"), "2");
  {
    auto f = open_staged_folder(dir / "new", why);
    ASSERT_TRUE(f) << why;
    write_file(f->path() + "/a.csv", "3");
  }  // not committed
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"new"});
  EXPECT_EQ(read_file(dir / "new/a.csv"), "2");
  {
    auto f = open_staged_folder(dir / "new/.", why);  // the folder by its own name
    ASSERT_TRUE(f) << why;
    write_file(f->path() + "/b.csv", "4");
    ASSERT_TRUE(f->commit()) << f->why();
  }
  EXPECT_EQ(read_file(dir / "new/b.csv"), "4");
  write_file(dir / "file", "x");
  EXPECT_FALSE(open_staged_folder(dir / "file", why));
  EXPECT_FALSE(open_staged_folder(dir / "missing/deeper", why));
}

// The signal handler's clean-up (remove_temp_files_now) removes a staged
// folder and what was written in it, and leaves the target as it was.
TEST(OutputModule, ASignalRemovesAStagedFolder) {
  TempDir dir("staged_signal");
  write_file(dir / "old.txt", "old");
  std::string why;
  auto f = open_staged_folder(dir / "set", why);
  ASSERT_TRUE(f) << why;
  for (int i = 0; i < 300; ++i) write_file(f->path() + "/f" + std::to_string(i), "x");  // more than one getdents64 buffer
  auto out = open_output(f->path() + "/writing.png", why);
  ASSERT_TRUE(out && out->write("half"));
  remove_temp_files_now();
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"old.txt"});
}

TEST(OutputModule, ASocketIsWrittenDirectly) {
  TempDir dir("socket");
  std::string path = dir / "sock";
  int listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(listener, 1), 0);
  std::string got;
  std::thread reader([&] {
    int c = ::accept(listener, nullptr, nullptr);
    char buf[256];
    ssize_t n;
    while ((n = ::read(c, buf, sizeof buf)) > 0) got.append(buf, static_cast<size_t>(n));
    ::close(c);
  });
  std::string why;
  EXPECT_TRUE(write_through(path, "through the socket", why)) << why;
  reader.join();
  ::close(listener);
  EXPECT_EQ(got, "through the socket");
  EXPECT_TRUE(fs::is_socket(path));
}

TEST(Output, NamesSameFileSeesThroughLinks) {
  TempDir dir("same");
  write_file(dir / "scene.sdf", "scene = sphere(1)\n");
  fs::create_symlink(dir / "scene.sdf", dir / "alias.sdf");
  EXPECT_TRUE(names_same_file(dir / "scene.sdf", dir / "alias.sdf"));
  EXPECT_TRUE(names_same_file(dir / "scene.sdf", dir.path.string() + "/./scene.sdf"));
  EXPECT_FALSE(names_same_file(dir / "scene.sdf", dir / "other.sdf"));
  EXPECT_FALSE(names_same_file("-", "-"));
}

// render shot_0001.sdf -o shot_%04d.sdf --frames 3 would write frame 1 over
// the scene: every frame path is checked before any work.
TEST(Output, FramesOverTheInputAreRefusedBeforeAnyWork) {
  TempDir dir("frames");
  std::string scene = dir / "shot_0001.sdf", err;
  write_file(scene, "scene = sphere(1)\n");
  fs::create_symlink(scene, dir / "img_0002.png");
  EXPECT_EQ(run_sdfc("render " + scene + " -o " + (dir / "shot_%04d.sdf") + " --frames 3 --size 8x8", nullptr, &err), 2);
  EXPECT_NE(err.find("over the input scene"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("render " + scene + " -o " + (dir / "img_%04d.png") + " --frames 3 --size 8x8", nullptr, &err), 2);
  EXPECT_EQ(read_file(scene), "scene = sphere(1)\n");
  EXPECT_EQ(names_in(dir.path), (std::vector<std::string>{"img_0002.png", "shot_0001.sdf"}));
}

TEST(Output, TimeMustBeFinite) {
  std::string scene = example("arms.sdf"), err;
  for (const char* cmd : {"eval", "probe"})
    for (const char* t : {"nan", "inf", "-inf"}) {
      EXPECT_EQ(run_sdfc(std::string(cmd) + " " + scene + " --at 0,0,0 --time " + t, nullptr, &err), 2) << cmd << t;
      EXPECT_NE(err.find("--time: '" + std::string(t) + "' is not a finite number"), std::string::npos) << err;
    }
  EXPECT_EQ(run_sdfc("render " + scene + " -o /tmp/sdfc_never_nan.png --time nan", nullptr, &err), 2);
  EXPECT_FALSE(fs::exists("/tmp/sdfc_never_nan.png"));
}

TEST(Output, TimeMustFitAFloat) {
  std::string scene = example("arms.sdf"), err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --at 0,0,0 --time 1e39", nullptr, &err), 2);
  EXPECT_NE(err.find("beyond the range of a float"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --at 0,0,0 --time 3e38", nullptr, &err), 0) << err;
  // The last frame of an animation is checked too: 1 + 1e40.
  TempDir dir("time");
  EXPECT_EQ(run_sdfc("render " + scene + " -o " + (dir / "f%d.png") + " --frames 2 --fps 1e-40 --size 8x8", nullptr, &err), 2);
  EXPECT_NE(err.find("the last frame's time"), std::string::npos) << err;
  EXPECT_TRUE(names_in(dir.path).empty());
}

TEST(Output, FramesThatWouldWriteOneFileOrAMissingFolderAreRefusedBeforeAnyWork) {
  TempDir dir("collide");
  std::string scene = example("arms.sdf"), err;
  for (const char* d : {"d0000", "d0001", "d0002"}) fs::create_directory(dir / d);
  EXPECT_EQ(run_sdfc("render " + scene + " -o " + (dir / "d%04d/../x.png") + " --frames 3 --size 8x8", nullptr, &err), 2);
  EXPECT_NE(err.find("frames 0 and 1 would both write"), std::string::npos) << err;
  fs::remove(dir / "d0001");
  EXPECT_EQ(run_sdfc("render " + scene + " -o " + (dir / "d%04d/x.png") + " --frames 3 --size 8x8 -v", nullptr, &err), 1);
  EXPECT_NE(err.find("cannot write the frames in"), std::string::npos) << err;
  EXPECT_EQ(err.find("EGL"), std::string::npos) << "a GL context was made: " << err;
  EXPECT_FALSE(fs::exists(dir / "d0000/x.png"));
}

TEST(Output, ALinkPlantedByAnotherUserInAStickyFolderIsNotFollowed) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to make a link owned by another user";
  TempDir dir("sticky");
  fs::create_directory(dir / "pub");
  ::chmod((dir / "pub").c_str(), 01777);
  write_file(dir / "victim", "precious\n");
  ::chmod((dir / "victim").c_str(), 0600);
  fs::create_symlink(dir / "victim", dir / "pub/out.frag");
  ASSERT_EQ(::lchown((dir / "pub/out.frag").c_str(), 65534, 65534), 0);
  std::string err;
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " -o " + (dir / "pub/out.frag"), nullptr, &err), 1);
  EXPECT_NE(err.find("sticky world-writable"), std::string::npos) << err;
  EXPECT_EQ(read_file(dir / "victim"), "precious\n");
  // Our own link there is followed, as any link elsewhere.
  ASSERT_EQ(::lchown((dir / "pub/out.frag").c_str(), 0, 0), 0);
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " -o " + (dir / "pub/out.frag"), nullptr, &err), 0) << err;
  EXPECT_NE(read_file(dir / "victim").find("map("), std::string::npos);
}

TEST(Output, ShaderBudgetMustBeAWholeNumberInRange) {
  std::string err;
  for (const char* b : {"-1", "99999999999999999999", "abc"})
    EXPECT_EQ(run_sdfc("probe " + example("arms.sdf") + " --at 0,0,0 --shader-budget " + b, nullptr, &err), 2) << b;
}

TEST(Output, GlslKeepsTheModeAndCleansStaleTemps) {
  TempDir dir("glsl");
  std::string out = dir / "map.glsl", stale = dir / temp_name("map.glsl", "Stale001");
  write_file(out, "old");
  ::chmod(out.c_str(), 0600);
  write_file(stale, "left by a SIGKILL");
  set_age(stale, 2 * 3600);
  ASSERT_EQ(run_sdfc("glsl " + example("arms.sdf") + " -o " + out), 0);
  EXPECT_EQ(mode_of(out), 0600u);
  EXPECT_NE(read_file(out).find("float map("), std::string::npos);
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"map.glsl"});
  ASSERT_EQ(sh("cd " + dir.path.string() + " && umask 027 && " + SDFC_BINARY + " glsl " + example("arms.sdf") + " -o new.glsl"), 0);
  EXPECT_EQ(mode_of(dir / "new.glsl"), 0640u);
}

// Exit 70 is for a generated shader that glslang or the driver rejects; an
// input that exhausts memory (an endless one, under a memory cap) is an
// input error.
TEST(Output, AnInputErrorIsNeverExit70) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ulimit -v and AddressSanitizer's shadow memory do not mix";
#else
  std::string bin = SDFC_BINARY;
  int rc = sh("ulimit -v 100000; " + bin + " check /dev/zero 2>/dev/null");
  EXPECT_EQ(rc, 1);
#endif
}

// Runs script as root in a private mount namespace (its mounts vanish with
// it); its exit status, 77 where namespaces or mounts are not allowed (the
// script's setup exits 77 when a mount fails).
int in_private_mounts(const std::string& script, std::string& out) {
  if (sh("unshare --mount --propagation private true 2>/dev/null") != 0) return 77;
  TempDir dir("ns");
  write_file(dir / "script.sh", script);
  int rc = sh("unshare --mount --propagation private sh " + (dir / "script.sh") + " > " + (dir / "out.txt") + " 2>&1");
  out = read_file(dir / "out.txt");
  return rc;
}

constexpr const char* kNoMounts = "no private mount namespace here (unshare --mount or mount refused)";

// /dev in the namespace is a tmpfs with real device nodes: the system's /dev
// is never at risk.
TEST(Output, DevicesAreWrittenDirectlyNeverReplaced) {
  std::string bin = SDFC_BINARY, scene = example("arms.sdf"), out;
  std::string script =
      "mount -t tmpfs tmpfs /dev && mknod -m 666 /dev/null c 1 3 && mknod -m 666 /dev/full c 1 7 || exit 77\n"
      "ln -s /proc/self/fd /dev/fd; ln -s /proc/self/fd/1 /dev/stdout\n" +
      bin + " glsl " + scene + " -o /dev/null; echo \"null $? $(stat -c %F /dev/null)\"\n" +
      bin + " glsl " + scene + " -o /dev/full 2>&1; echo \"full $?\"\n" +
      bin + " glsl " + scene + " -o /dev/stdout | grep -c 'float map('; echo \"stdout $(stat -c %F /dev/stdout)\"\n" +
      "echo \"left: $(ls -A /dev | tr '\\n' ' ')\"\n";
  int rc = in_private_mounts(script, out);
  if (rc == 77) GTEST_SKIP() << kNoMounts;
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("null 0 character special file"), std::string::npos) << out;
  EXPECT_NE(out.find("No space left on device"), std::string::npos) << out;
  EXPECT_NE(out.find("full 1"), std::string::npos) << out;
  EXPECT_NE(out.find("1\nstdout symbolic link"), std::string::npos) << out;
  EXPECT_NE(out.find("left: fd full null stdout \n"), std::string::npos) << "no temporary file in /dev: " << out;
}

// The first finding: as root, render -o /dev/null replaced the device.
TEST(Output, GpuRenderToADeviceWritesItDirectly) {
  std::string bin = SDFC_BINARY, scene = example("arms.sdf"), out;
  std::string script =
      "mount -t tmpfs tmpfs /dev && mknod -m 666 /dev/null c 1 3 && mknod -m 666 /dev/full c 1 7 || exit 77\n" + bin +
      " render " + scene + " -o /dev/null --size 16x16 2>&1; echo \"null $? $(stat -c %F /dev/null)\"\n" + bin +
      " render " + scene + " -o /dev/full --size 16x16 2>&1; echo \"full $?\"\n" +
      "echo \"left: $(ls -A /dev | tr '\\n' ' ')\"\n";
  int rc = in_private_mounts(script, out);
  if (rc == 77) GTEST_SKIP() << kNoMounts;
  ASSERT_EQ(rc, 0) << out;
  if (out.find("null 3") != std::string::npos) GTEST_SKIP() << "no GL context here: " << out;
  EXPECT_NE(out.find("null 0 character special file"), std::string::npos) << out;
  EXPECT_NE(out.find("No space left on device\nfull 1"), std::string::npos) << out;
  EXPECT_NE(out.find("left: full null \n"), std::string::npos) << "no temporary file in /dev: " << out;
}

// Found before any GL work: a read-only directory (a read-only bind mount, as
// root ignores chmod) and a path under a file.
TEST(Output, AnUnwritableOutputIsFoundBeforeRendering) {
  TempDir dir("ro");
  fs::create_directories(dir.path / "ro");
  write_file(dir / "file", "x");
  std::string bin = SDFC_BINARY, heavy = example("columns_detail.sdf"), out, err;
  double cpu0 = children_cpu_seconds();
  EXPECT_EQ(run_sdfc("render " + heavy + " -o " + (dir / "file/out.png") + " --size 4096x4096 -v", nullptr, &err), 1);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one message, and no GL context made: " << err;
  EXPECT_NE(err.find("cannot write"), std::string::npos) << err;
  std::string script = "mount --bind " + (dir / "ro") + " " + (dir / "ro") + " && mount -o remount,ro,bind " +
                       (dir / "ro") + " || exit 77\n" + bin + " render " + heavy + " -o " + (dir / "ro/out.png") +
                       " --size 4096x4096 -v; echo \"rc $?\"\n";
  int rc = in_private_mounts(script, out);
  double s = children_cpu_seconds() - cpu0;
  EXPECT_LT(s, 5.0 * kSlowdown) << "a 4096x4096 render of this scene takes over 10 s of CPU: the check came after it";
  if (rc == 77) GTEST_SKIP() << kNoMounts;
  EXPECT_NE(out.find("Read-only file system\nrc 1"), std::string::npos) << out;
  EXPECT_TRUE(names_in(dir.path / "ro").empty());
}

// The bytes of a small render to a file, or empty when there is no GL.
std::string reference_png(const TempDir& dir, std::string& err) {
  int rc = run_sdfc("render " + example("arms.sdf") + " -o " + (dir / "ref.png") + " --size 64x36", nullptr, &err);
  return rc == 0 ? read_file(dir / "ref.png") : "";
}

TEST(Output, GpuRenderWritesAPngToStandardOutputAndFifos) {
  TempDir dir("stdout");
  std::string err, png;
  std::string ref = reference_png(dir, err);
  if (ref.empty()) GTEST_SKIP() << "no GL context here: " << err;
  ASSERT_TRUE(is_png(ref));
  ASSERT_EQ(run_sdfc("render " + example("arms.sdf") + " -o - --size 64x36", &png, &err), 0) << err;
  EXPECT_EQ(png, ref);
  EXPECT_FALSE(fs::exists("-"));
  ASSERT_EQ(sh("mkfifo " + (dir / "fifo")), 0);
  std::string cmd = "cat " + (dir / "fifo") + " > " + (dir / "got.png") + " & " + SDFC_BINARY + " render " +
                    example("arms.sdf") + " -o " + (dir / "fifo") + " --size 64x36; rc=$?; wait; exit $rc";
  ASSERT_EQ(sh(cmd), 0);
  EXPECT_EQ(read_file(dir / "got.png"), ref) << "the FIFO's reader gets the whole PNG";
  EXPECT_EQ(fs::status(dir / "fifo").type(), fs::file_type::fifo);
}

// SIGINT, SIGTERM and SIGHUP a second into a long single frame: the exit
// status says which, the old PNG is untouched, no temporary file is left,
// and the stop comes within a tile or two (not after the frame).
TEST(Output, GpuSignalsStopASingleLargeFrame) {
  TempDir dir("signals");
  std::string err;
  std::string ref = reference_png(dir, err);
  if (ref.empty()) GTEST_SKIP() << "no GL context here: " << err;
  std::string script;
  // INT2: a second signal right after the first exits at once, without
  // waiting for the tile in progress (a different one: two SIGINTs may merge
  // into one while pending)
  std::map<std::string, std::string> kill{{"INT", "-INT"}, {"TERM", "-TERM"}, {"HUP", "-HUP"}, {"INT2", "-INT $pid; kill -TERM"}};
  for (const auto& [name, k] : kill) {
    std::string d = dir / name;
    fs::create_directories(d);
    fs::copy_file(dir / "ref.png", d + "/out.png");
    script += "(" + std::string(SDFC_BINARY) + " render " + example("columns_detail.sdf") + " -o " + d +
              "/out.png --size 4096x4096 2>" + d + ".err & pid=$!; sleep 1; kill " + k + " $pid; s=$(date +%s%N); wait $pid; echo $? >" +
              d + ".rc; echo $(( ($(date +%s%N) - s) / 1000000 )) >" + d + ".ms) &\n";
  }
  ASSERT_EQ(sh(script + "wait"), 0);
  std::map<std::string, std::string> code{{"INT", "130\n"}, {"TERM", "143\n"}, {"HUP", "129\n"}, {"INT2", "143\n"}};
  for (const auto& [sig, rc] : code) {
    std::string d = dir / sig, message = read_file(d + ".err");
    if (sig == "INT2") {  // exit at the second, or at the first where it came outside the tiles
      std::string got = read_file(d + ".rc");
      EXPECT_TRUE((got == "143\n" && message == "sdfc: interrupted by SIGTERM\n") ||
                  (got == "130\n" && message == "sdfc: interrupted by SIGINT\n")) << got << message;
    } else {
      EXPECT_EQ(read_file(d + ".rc"), rc) << sig << ": " << message;
      EXPECT_NE(message.find("interrupted by SIG" + sig), std::string::npos) << message;
    }
    EXPECT_LT(std::stoi(read_file(d + ".ms")), 2000) << sig << " was not acted on promptly";
    EXPECT_EQ(read_file(d + "/out.png"), ref) << sig << ": the old output changed";
    EXPECT_EQ(names_in(d), std::vector<std::string>{"out.png"}) << sig << ": a temporary file was left";
  }
}

}  // namespace
}  // namespace sdf::test
