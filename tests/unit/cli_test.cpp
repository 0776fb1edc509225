// The command line is a contract: exit statuses, output formats and flags.
#include <gtest/gtest.h>

#include "blocks.h"
#include "builtins.h"
#include "test_util.h"

namespace sdf::test {
namespace {

std::string example(const char* name) { return source_dir() + "/examples/" + name; }

std::string temp_file(const std::string& name, const std::string& text) {
  auto path = std::filesystem::temp_directory_path() / ("sdfc_cli_" + std::to_string(::getpid()) + "_" + name);
  write_file(path, text);
  return path.string();
}

TEST(Cli, ExitStatuses) {
  EXPECT_EQ(run_sdfc("check " + example("arms.sdf")), 0);
  EXPECT_EQ(run_sdfc("check " + temp_file("bad.sdf", "scene = spehre(1)\n")), 1);
  EXPECT_EQ(run_sdfc("check /nonexistent/file.sdf"), 1);
  EXPECT_EQ(run_sdfc("check"), 2);
  EXPECT_EQ(run_sdfc("frobnicate"), 2);
  EXPECT_EQ(run_sdfc("eval " + example("arms.sdf")), 2);  // neither --at nor --points
  EXPECT_EQ(run_sdfc("dump --stage bogus " + example("arms.sdf")), 2);
  std::string out;
  EXPECT_EQ(run_sdfc("--version", &out), 0);
  EXPECT_NE(out.find("sdfc "), std::string::npos);
  EXPECT_EQ(run_sdfc("--help", &out), 0);
  for (const char* sub : {"check", "dump", "eval", "builtins"}) {
    EXPECT_EQ(run_sdfc(std::string(sub) + " --help"), 0);
  }
}

// Every command that prints: its standard output on /dev/full (every write
// fails with ENOSPC) is an error, exit 1 with the reason; the same command
// on /dev/null succeeds, so the failure is the output's.
TEST(Cli, EveryCommandFailsWhenStandardOutputCannotBeWritten) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  std::string scene = example("arms.sdf"), warned = temp_file("warned.sdf", "let unused = 1\nscene = sphere(1)\n");
  for (const std::string& args : std::vector<std::string>{"builtins", "knobs", "--version", "--help", "check --help", "man", "completions bash",
                           "check --format json " + warned, "dump " + scene, "dump --stage ast " + scene,
                           "dump --stage tape " + scene, "dump --stage lipschitz " + scene, "dump --stage bounds " + scene,
                           "eval " + scene + " --at 0,0,0", "audit " + scene + " --samples 10", "crosscheck " + scene + " --backend cpu --samples 5", "glsl " + scene,
                           "glsl " + scene + " -o -", "html " + scene + " -o -"}) {
    std::string err;
    EXPECT_EQ(run_sdfc(args + " > /dev/null", nullptr, &err), 0) << args << "\n" << err;
    EXPECT_EQ(run_sdfc(args + " > /dev/full", nullptr, &err), 1) << args;
    EXPECT_NE(err.find("sdfc: error: cannot write standard output: No space left on device"), std::string::npos)
        << args << "\n" << err;
  }
}

// A command that printed nothing has nothing to fail on, even with standard
// output closed.
TEST(Cli, NothingWrittenToAClosedStandardOutputIsNoError) {
  EXPECT_EQ(run_sdfc("check " + example("arms.sdf") + " >&-"), 0);
  EXPECT_EQ(run_sdfc("check " + example("arms.sdf") + " > /dev/full"), 0);
}

// Counts, --set and --half are read strictly: a repeated name, a sign, a
// space, hexadecimal or a wrap-around is a usage error naming the flag.
TEST(Cli, FlagNumbersAreStrict) {
  std::string scene = temp_file("strict.sdf", "param r = 1 in [0, 2]\nscene = sphere(r)\n"), err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --set r=1 --set r=2 --at 0,0,0", nullptr, &err), 2);
  EXPECT_NE(err.find("--set r=1 and --set r=2 both set 'r'"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --set r=1 --set r=1 --at 0,0,0"), 2) << "the same value twice too";
  for (const char* bad : {"-1", "+2", "' 2'", "'2 '", "0x2", "1e1", "2.0", "18446744073709551617", "''"}) {
    EXPECT_EQ(run_sdfc("eval " + scene + " --at 0,0,0 --threads " + bad, nullptr, &err), 2) << bad;
    EXPECT_NE(err.find("--threads"), std::string::npos) << bad << "\n" << err;
    EXPECT_EQ(run_sdfc("audit " + scene + " --samples " + bad, nullptr, &err), 2) << bad;
    EXPECT_NE(err.find("--samples"), std::string::npos) << bad << "\n" << err;
  }
  EXPECT_EQ(run_sdfc("eval " + scene + " --at 0,0,0 --threads 02"), 0) << "plain digits";
  for (const char* bad : {"0", "-0", "-1", "nan", "inf", "1e400", "0x1p1", "''"}) {
    EXPECT_EQ(run_sdfc("audit " + scene + " --samples 10 --half " + bad, nullptr, &err), 2) << bad;
    EXPECT_NE(err.find("--half"), std::string::npos) << bad << "\n" << err;
    EXPECT_EQ(run_sdfc("dump --stage lipschitz " + scene + " --half " + bad, nullptr, &err), 2) << bad;
    EXPECT_NE(err.find("--half"), std::string::npos) << bad << "\n" << err;
  }
  EXPECT_EQ(run_sdfc("audit " + scene + " --samples 10 --half 1e-300"), 0);
  EXPECT_EQ(run_sdfc("audit " + scene + " --samples 10 --half 2e30", nullptr, &err), 2);
}

// An empty value would otherwise read as "not given" (mesh's --bounds then
// framed the scene itself): a usage error naming the option, no file made.
TEST(Cli, EmptyValuesAreUsageErrors) {
  std::string scene = example("arms.sdf"), out = temp_file("empty_out.stl", "");
  std::filesystem::remove(out);
  for (const auto& [args, name] : std::vector<std::pair<std::string, std::string>>{
           {"mesh " + scene + " -o " + out + " --bounds ''", "--bounds"},
           {"render " + scene + " -o " + out + " --eye ''", "--eye"},
           {"render " + scene + " -o ''", "--output"},
           {"render " + scene + " -o " + out + " --shard ''", "--shard"},
           {"render " + scene + " -o " + out + " --quality ''", "--quality"},
           {"eval " + scene + " --at ''", "--at"},
           {"eval " + scene + " --at 0,0,0 -o ''", "--output"},
           {"check ''", "SCENE"}}) {
    std::string err;
    EXPECT_EQ(run_sdfc(args, nullptr, &err), 2) << args;
    EXPECT_NE(err.find("sdfc: error: " + name + " needs a value, got ''"), std::string::npos) << args << "\n" << err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

TEST(Cli, DiagnosticsGoToStderrWithLocation) {
  std::string out, err;
  std::string path = temp_file("typo.sdf", "let r = 1\nscene = sphere(rr)\n");
  EXPECT_EQ(run_sdfc("check " + path, &out, &err), 1);
  EXPECT_TRUE(out.empty());
  EXPECT_NE(err.find(":2:16: error[E0301]: unknown name 'rr' (did you mean 'r'?)"), std::string::npos) << err;
  EXPECT_NE(err.find("^^"), std::string::npos);
}

TEST(Cli, EvalFormatsAndOrder) {
  std::string scene = temp_file("s.sdf", "scene = sphere(1)\n");
  std::string out;
  ASSERT_EQ(run_sdfc("eval " + scene + " --at 2,0,0 0,0,0 0.1,0.2,0.3", &out), 0);
  EXPECT_EQ(out, "1\n-1\n-0.625834227\n");
  ASSERT_EQ(run_sdfc("eval --double " + scene + " --at 0.1,0.2,0.3", &out), 0);
  EXPECT_EQ(out, "-0.62583426132260578\n");  // 1 - sqrt(0.14)
}

TEST(Cli, EvalPointsFileAndStdin) {
  std::string scene = temp_file("s2.sdf", "scene = sphere(1)\n");
  std::string pts = temp_file("pts.txt", "# a comment\n2 0 0\n\n0,0,0  # trailing\n 3 , 0 , 0\n");
  std::string out;
  ASSERT_EQ(run_sdfc("eval " + scene + " --points " + pts, &out), 0);
  EXPECT_EQ(out, "1\n-1\n2\n");
  ASSERT_EQ(run_sdfc("eval " + scene + " --points - < " + pts, &out), 0);
  EXPECT_EQ(out, "1\n-1\n2\n");
  std::string bad = temp_file("badpts.txt", "1 2 3\n1 2\n");
  std::string err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --points " + bad, &out, &err), 1);
  EXPECT_NE(err.find(bad + ":2:4: error: "), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --at 1,2"), 2);
  EXPECT_EQ(run_sdfc("eval " + scene + " --at 1,2,3 --points " + pts), 2);
}

TEST(Cli, EvalSetAndTime) {
  std::string scene = temp_file("s3.sdf", "param r = 1 in [0, 3]\nscene = sphere(r + t)\n");
  std::string out, err;
  ASSERT_EQ(run_sdfc("eval " + scene + " --set r=2 --time 0.5 --at 5,0,0", &out), 0);
  EXPECT_EQ(out, "2.5\n");
  EXPECT_EQ(run_sdfc("eval " + scene + " --set r=9 --at 0,0,0", &out, &err), 2);
  EXPECT_NE(err.find("range"), std::string::npos);
  EXPECT_EQ(run_sdfc("eval " + scene + " --set rr=1 --at 0,0,0", &out, &err), 2);
  EXPECT_NE(err.find("did you mean 'r'"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --set r=abc --at 0,0,0"), 2);
}

TEST(Cli, DumpStages) {
  std::string out;
  for (const char* stage : {"ast", "ir", "tape"}) {
    ASSERT_EQ(run_sdfc(std::string("dump --stage ") + stage + " " + example("arms_bulge.sdf"), &out), 0) << stage;
    EXPECT_GT(std::count(out.begin(), out.end(), '\n'), 10) << stage;
  }
  ASSERT_EQ(run_sdfc("dump " + example("arms_bulge.sdf"), &out), 0);
  EXPECT_NE(out.find("= param bulge"), std::string::npos);
}

// The corpus of broken files: every annotated scene with an expected error
// makes `sdfc check` exit 1 with that id on stderr; the others exit 0.
TEST(Cli, CheckExitStatusOverTheLangCorpus) {
  for (const auto& path : files_under(source_dir() + "/tests/lang", ".sdf")) {
    std::string text = read_file(path), err;
    size_t at = text.find("// error: ");
    int want = at == std::string::npos ? 0 : 1;
    EXPECT_EQ(run_sdfc("check '" + path.string() + "'", nullptr, &err), want) << path << "\n" << err;
    if (want == 1) {
      std::string id = text.substr(at + 10, 5);
      EXPECT_NE(err.find("error[" + id + "]"), std::string::npos) << path << ": no " << id << " in\n" << err;
    }
  }
}

TEST(Cli, GlslWritesValidatedShaders) {
  std::string out;
  ASSERT_EQ(run_sdfc("glsl " + example("arms.sdf"), &out), 0);
  EXPECT_EQ(out.rfind("#version 330 core\n", 0), 0u);
  EXPECT_NE(out.find("float map(vec3 p)"), std::string::npos);
  ASSERT_EQ(run_sdfc("glsl --vertex", &out), 0);
  EXPECT_NE(out.find("gl_VertexID"), std::string::npos);
  auto path = std::filesystem::temp_directory_path() / ("sdfc_cli_" + std::to_string(::getpid()) + ".frag");
  ASSERT_EQ(run_sdfc("glsl " + example("arms.sdf") + " -o " + path.string(), &out), 0);
  EXPECT_TRUE(out.empty());
  EXPECT_NE(read_file(path).find("float map(vec3 p)"), std::string::npos);
  EXPECT_EQ(run_sdfc("glsl " + temp_file("typo2.sdf", "scene = spehre(1)\n") + " -o " + path.string()), 1);
  EXPECT_NE(read_file(path).find("float map(vec3 p)"), std::string::npos) << "a failed run must leave the old file";
  std::filesystem::remove(path);
}

TEST(Cli, RenderWritesAPngOrFailsCleanly) {
  auto path = std::filesystem::temp_directory_path() / ("sdfc_cli_" + std::to_string(::getpid()) + ".png");
  std::string out, err;
  int rc = run_sdfc("render " + example("arms.sdf") + " -o " + path.string() + " --size 64x36 --verbose", &out, &err);
  if (rc == 3) GTEST_SKIP() << "no GL context here: " << err;
  ASSERT_EQ(rc, 0) << err;
  EXPECT_NE(err.find("sdfc: "), std::string::npos) << "--verbose names the backend";
  std::string png = read_file(path);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(run_sdfc("render " + temp_file("typo3.sdf", "scene = spehre(1)\n") + " -o " + path.string()), 1);
  EXPECT_EQ(read_file(path), png) << "a failed render must leave the old PNG intact";
  EXPECT_EQ(run_sdfc("render " + example("arms.sdf") + " -o " + path.string() + " --size 100000x100000", nullptr, &err), 2);
  EXPECT_NE(err.find("out of range"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("render " + example("arms.sdf") + " -o " + path.string() + " --size 12x"), 2);
  EXPECT_EQ(run_sdfc("render " + example("arms.sdf") + " -o " + path.string() + " --backend vulkan"), 2);
  std::filesystem::remove(path);
}

TEST(Cli, RenderExitsWith3WithoutAGlContext) {
  std::string err;
  // glvnd with no vendor library: EGL has no platform to offer
  EXPECT_EQ(run_sdfc("render " + example("arms.sdf") + " -o /tmp/sdfc_never.png --backend egl-surfaceless", nullptr, &err,
                     "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent"),
            3);
  EXPECT_NE(err.find("no GL context could be made"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists("/tmp/sdfc_never.png"));
}

TEST(Cli, ProbePrintsWhatEvalPrints) {
  std::string scene = temp_file("probe.sdf", "scene = sphere(1)\n"), a, b, err;
  int rc = run_sdfc("probe " + scene + " --at 2,0,0 0,0,0 0.5,0.5,0.5", &a, &err);
  if (rc == 3) GTEST_SKIP() << "no GL context here: " << err;
  ASSERT_EQ(rc, 0) << err;
  ASSERT_EQ(run_sdfc("eval " + scene + " --at 2,0,0 0,0,0 0.5,0.5,0.5", &b), 0);
  EXPECT_EQ(a, b);
  ASSERT_EQ(run_sdfc("probe --gradient " + scene + " --at 2,0,0", &a), 0);
  float d, gx, gy, gz;
  ASSERT_EQ(std::sscanf(a.c_str(), "%f %f %f %f", &d, &gx, &gy, &gz), 4) << a;
  EXPECT_FLOAT_EQ(d, 1);
  EXPECT_NEAR(gx, 1, 1e-3);
  EXPECT_NEAR(gy, 0, 1e-3);
  EXPECT_NEAR(gz, 0, 1e-3);
}

TEST(Cli, BuiltinsListsEveryDeclaration) {
  std::string out;
  ASSERT_EQ(run_sdfc("builtins", &out), 0);
  for (const BuiltinDecl& d : builtins()) {
    EXPECT_NE(out.find(signature(d)), std::string::npos) << d.name;
  }
  // and every entry of every render block, with its type, range and default
  for (const EntryDecl& e : block_entries())
    EXPECT_NE(out.find(describe(e)), std::string::npos) << block_name(e.block) << "." << e.name;
}

// The language reference's Built-ins table names every built-in.
TEST(Cli, LanguageReferenceDocumentsEveryBuiltin) {
  std::string page = read_file(source_dir() + "/docs/language.md");
  for (const BuiltinDecl& d : builtins()) {
    std::string name = std::string("`") + d.name;
    bool listed = page.find(name + "`") != std::string::npos || page.find(name + "(") != std::string::npos;
    EXPECT_TRUE(listed) << d.name << " is not in docs/language.md";
  }
}

}  // namespace
}  // namespace sdf::test
