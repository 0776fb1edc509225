// Every limit, each with an input just under it (accepted) and one just over
// it (its own error, naming the limit), never a crash or an exhaustion.
#include <gtest/gtest.h>
#include <chrono>
#include <filesystem>
#include <vector>

#include "test_util.h"

namespace sdf::test {
namespace {

std::vector<std::string> codes_of(const std::string& text, const CompileOptions& o = {}) {
  return diag_codes(compile("limit.sdf", text, o));
}

TEST(Limits, SourceSize) {
  std::string ok = "scene = sphere(1)\n";
  ok.resize(4u << 20, ' ');
  EXPECT_TRUE(codes_of(ok).empty());
  std::string over = ok + " ";
  std::vector<std::string> want{"E0002"};
  EXPECT_EQ(codes_of(over), want);
  Compilation c = compile("limit.sdf", over);
  EXPECT_NE(c.diags.all()[0].message.find("source size limit is 4194304 bytes"), std::string::npos);
}

TEST(Limits, TokenLength) {
  auto scene = [](size_t n) { return "let " + std::string(n, 'a') + " = 1\nscene = sphere(" + std::string(n, 'a') + ")\n"; };
  EXPECT_TRUE(codes_of(scene(256)).empty());
  Compilation c = compile("limit.sdf", scene(257));
  ASSERT_FALSE(c.diags.all().empty());
  EXPECT_EQ(c.diags.all()[0].id, DiagId::E0105);
  EXPECT_NE(c.diags.all()[0].message.find("token length limit is 256"), std::string::npos);
  std::string number = "scene = sphere(1." + std::string(300, '0') + ")\n";
  EXPECT_EQ(codes_of(number), std::vector<std::string>{"E0105"});
}

TEST(Limits, NestingDepth) {
  auto nest = [](int n) { return "scene = sphere(" + std::string(size_t(n), '(') + "1" + std::string(size_t(n), ')') + ")\n"; };
  EXPECT_TRUE(codes_of(nest(200)).empty());
  std::vector<std::string> over = codes_of(nest(256));
  ASSERT_FALSE(over.empty());
  EXPECT_EQ(over[0], "E0202");
  auto blocks = [](int n) {
    std::string s = "scene = sphere(";
    for (int i = 0; i < n; ++i) s += "{ ";
    s += "1";
    for (int i = 0; i < n; ++i) s += " }";
    return s + ")\n";
  };
  EXPECT_TRUE(codes_of(blocks(100)).empty());
  EXPECT_EQ(codes_of(blocks(300))[0], "E0202");
}

TEST(Limits, DefinitionDepth) {
  auto chain = [](int n) {
    std::string s = "let a0 = p.x\n";
    for (int i = 1; i < n; ++i) s += "let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " + 1\n";
    return s + "scene = a" + std::to_string(n - 1) + "\n";
  };
  EXPECT_TRUE(codes_of(chain(200)).empty());
  EXPECT_EQ(codes_of(chain(600)), std::vector<std::string>{"E0506"});
  // each let here nests two expressions (the name, the sum): 255 lets fit
  // in the 512 levels, 256 do not, and the message says so
  EXPECT_TRUE(codes_of(chain(255)).empty());
  Compilation c = compile("limit.sdf", chain(256));
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0506"});
  const Diagnostic& d = c.diags.all()[0];
  EXPECT_NE(d.message.find("a chain of 256 definitions"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("from 'a255' to 'a0'"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("the limit is 512 nested expressions"), std::string::npos) << d.message;
  EXPECT_EQ(c.source->line_col(d.span.begin).line, 1u) << "hit in the innermost let, a0";
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_NE(d.notes[0].message.find("the chain starts with let 'a255'"), std::string::npos);
  EXPECT_EQ(c.source->line_col(d.notes[0].span.begin).line, 256u);
}

TEST(Limits, TotalLoopTrips) {
  // 64 outer trips + 64 unrollings of the inner loop; identical spheres,
  // so the node limit stays far away and only the trips count
  auto nest = [](int inner) {
    return "scene = union(for i in 0..64 { union(for j in 0.." + std::to_string(inner) + " { sphere(1) }) })\n";
  };
  EXPECT_TRUE(codes_of(nest(1023)).empty());  // 64 + 64 * 1023 = 65536
  Compilation c = compile("limit.sdf", nest(1024));
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0507"});
  EXPECT_NE(c.diags.all()[0].message.find("the limit on all loop trips together is 65536"), std::string::npos);
}

// Calls no memo can share (the arguments differ in form): the work limit.
TEST(Limits, EvalSteps) {
  auto chain = [](int levels) {
    std::string s = "fn f0(x) = x\n";
    for (int k = 1; k <= levels; ++k)
      s += "fn f" + std::to_string(k) + "(x) = f" + std::to_string(k - 1) + "(x * 2) + f" + std::to_string(k - 1) +
           "(2 * x)\n";
    return s + "scene = sphere(1) + 0 * f" + std::to_string(levels) + "(p.x)\n";
  };
  EXPECT_TRUE(codes_of(chain(14)).empty());  // 2^14 calls, well under
  CompileOptions tight;
  tight.check.max_eval_steps = 1000;
  Compilation c = compile("limit.sdf", chain(14), tight);
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0508"});
  EXPECT_NE(c.diags.all()[0].message.find("the limit is 1000"), std::string::npos);
  EXPECT_EQ(codes_of(chain(40)), std::vector<std::string>{"E0508"});  // 2^40 calls: stopped at 2^20 steps
}

TEST(Limits, LoopTrips) {
  auto loop = [](int n) { return "scene = union(for i in 0.." + std::to_string(n) + " { sphere(0.1 + i * 0.001) })\n"; };
  EXPECT_TRUE(codes_of(loop(1024)).empty());
  Compilation c = compile("limit.sdf", loop(1025));
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0502"});
  EXPECT_NE(c.diags.all()[0].message.find("the loop limit is 1024"), std::string::npos);
}

TEST(Limits, IrNodes) {
  // 1000 trips of a few nodes each; a limit just under and just over what it needs
  std::string scene = "scene = union(for i in 0..1000 { sphere(1 + i * 0.001) + sin(p.x * (i + 1)) })\n";
  Compilation full = compile_ok(scene);
  ASSERT_TRUE(full.scene);
  CompileOptions roomy, tight;
  roomy.ir.max_nodes = 20000;
  tight.ir.max_nodes = 4000;
  EXPECT_TRUE(codes_of(scene, roomy).empty());
  Compilation c = compile("limit.sdf", scene, tight);
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0503"});
  EXPECT_NE(c.diags.all()[0].message.find("limit of 4000 nodes"), std::string::npos);
}

TEST(Limits, ErrorCount) {
  std::string text;
  for (int i = 0; i < 50; ++i) text += "let a" + std::to_string(i) + " = )\n";
  EXPECT_EQ(compile("limit.sdf", text).diags.error_count(), 50);
  text += "let b = )\n";
  Compilation c = compile("limit.sdf", text);
  EXPECT_EQ(c.diags.error_count(), 51);
  EXPECT_EQ(c.diags.all().back().id, DiagId::E0204);
}

TEST(Limits, ImageSizeIsCheckedBeforeAnyAllocation) {
  std::string scene = source_dir() + "/examples/arms.sdf", err;
  EXPECT_EQ(run_sdfc("render " + scene + " -o /tmp/sdfc_limit.png --size 16385x1", nullptr, &err), 2);
  EXPECT_NE(err.find("each side from 1 to 16384"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("render " + scene + " -o /tmp/sdfc_limit.png --size 100000x100000", nullptr, &err), 2);
  EXPECT_EQ(run_sdfc("render " + scene + " -o /tmp/sdfc_limit.png --size 0x10", nullptr, &err), 2);
  EXPECT_FALSE(std::filesystem::exists("/tmp/sdfc_limit.png"));
}

TEST(SafeOutput, NeverWritesOverTheInputScene) {
  auto dir = std::filesystem::temp_directory_path();
  auto scene = dir / ("sdfc_self_" + std::to_string(::getpid()) + ".sdf");
  write_file(scene, "scene = sphere(1)\n");
  EXPECT_EQ(run_sdfc("glsl " + scene.string() + " -o " + scene.string()), 2);
  EXPECT_EQ(run_sdfc("render " + scene.string() + " -o " + scene.string()), 2);
  EXPECT_EQ(read_file(scene), "scene = sphere(1)\n");
  std::filesystem::remove(scene);
}

// A render killed half way (SIGKILL: nothing can be caught) leaves the
// previous image exactly as it was. Its temporary file, made before the
// render, may stay; a later run removes it once it is an hour old.
TEST(SafeOutput, AnInterruptedRenderLeavesTheOldPngIntact) {
  auto dir = std::filesystem::temp_directory_path() / ("sdfc_kill_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string png = (dir / "out.png").string(), err;
  std::string scene = source_dir() + "/examples/columns_detail.sdf";
  int rc = run_sdfc("render " + scene + " -o " + png + " --size 64x36", nullptr, &err);
  if (rc == 3) GTEST_SKIP() << "no GL context here: " << err;
  ASSERT_EQ(rc, 0) << err;
  std::string before = read_file(png);
  // a long render, killed after a moment
  std::string cmd = std::string(SDFC_BINARY) + " render " + scene + " -o " + png +
                    " --size 4096x4096 & pid=$!; sleep 1; kill -9 $pid; wait $pid 2>/dev/null; true";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  // the old image, or (on a machine fast enough to finish in a second) the
  // whole new one: never a part of either
  std::string after = read_file(png);
  bool whole_new = after.size() > 33 && after.compare(after.size() - 8, 4, "IEND") == 0 &&
                   after.compare(16, 4, std::string("\0\0\x10\0", 4)) == 0;
  EXPECT_TRUE(after == before || whole_new);
  std::vector<std::filesystem::path> left;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename() != "out.png") left.push_back(e.path());
  ASSERT_LE(left.size(), 1u) << "at most the killed run's temporary file";
  if (!left.empty()) {
    std::string name = left[0].filename().string();
    EXPECT_EQ(name.rfind(".out.png.sdfc-", 0), 0u) << name;
    auto an_hour_ago = std::filesystem::file_time_type::clock::now() - std::chrono::minutes(61);
    std::filesystem::last_write_time(left[0], an_hour_ago);
    ASSERT_EQ(run_sdfc("render " + scene + " -o " + png + " --size 64x36", nullptr, &err), 0) << err;
    EXPECT_FALSE(std::filesystem::exists(left[0])) << "a later run removes a stale temporary file";
  }
  std::filesystem::remove_all(dir);
}

TEST(Limits, FrameCount) {
  std::string scene = source_dir() + "/examples/arms.sdf", err;
  EXPECT_EQ(run_sdfc("render " + scene + " -o /tmp/sdfc_f_%04d.png --frames 100001", nullptr, &err), 2);
  EXPECT_NE(err.find("--frames must be from 1 to 100000"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("render " + scene + " -o /tmp/sdfc_f.png --frames 2", nullptr, &err), 2);
  EXPECT_EQ(run_sdfc("render " + scene + " -o /tmp/sdfc_f_%s.png --frames 2", nullptr, &err), 2);
}

// Ctrl-C during an animation stops between tiles, with exit 130; every frame
// on disk is whole, and the one being drawn leaves no temporary file. The
// signal is sent once the first frame is on disk (however slow the machine),
// and the render is then still drawing: 5,000 frames take minutes.
TEST(SafeOutput, CtrlCStopsAnAnimationBetweenTiles) {
  auto dir = std::filesystem::temp_directory_path() / ("sdfc_int_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string scene = source_dir() + "/examples/columns_detail.sdf";
  std::string cmd = std::string(SDFC_BINARY) + " render " + scene + " -o " + (dir / "f_%04d.png").string() +
                    " --frames 5000 --size 320x180 2>" + (dir / "err.txt").string() +
                    " & pid=$!; while [ ! -e " + (dir / "f_0000.png").string() + " ] && kill -0 $pid 2>/dev/null; do sleep 0.05; done; " +
                    "kill -INT $pid; wait $pid; echo $? > " + (dir / "rc.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::string rc = read_file(dir / "rc.txt"), err = read_file(dir / "err.txt");
  if (rc == "3\n") GTEST_SKIP() << "no GL context here: " << err;
  EXPECT_EQ(rc, "130\n") << err;
  EXPECT_NE(err.find("interrupted by SIGINT"), std::string::npos) << err;
  size_t frames = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    if (name == "err.txt" || name == "rc.txt") continue;
    ASSERT_EQ(name.rfind("f_", 0), 0u) << "a stray file: " << name;
    std::string png = read_file(e.path());
    EXPECT_EQ(png.compare(png.size() - 8, 4, "IEND"), 0) << name << " is not a whole PNG";
    ++frames;
  }
  EXPECT_GE(frames, 1u);
  EXPECT_LT(frames, 5000u);
  std::filesystem::remove_all(dir);
}

TEST(Limits, ParametersOfAFunction) {
  auto scene = [](int n) {
    std::string params, args;
    for (int i = 0; i < n; ++i) {
      params += (i ? ", a" : "a") + std::to_string(i);
      args += i ? ", 1" : "1";
    }
    return "fn f(" + params + ") = a0 + a" + std::to_string(n - 1) + "\nscene = sphere(1) + 0 * f(" + args + ")\n";
  };
  EXPECT_TRUE(codes_of(scene(256)).empty());
  Compilation c = compile("limit.sdf", scene(257));
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0509"});  // once: its calls add nothing
  ASSERT_FALSE(c.diags.all().empty());
  EXPECT_NE(c.diags.all()[0].message.find("the limit on parameters of a function is 256"), std::string::npos);
}

}  // namespace
}  // namespace sdf::test
