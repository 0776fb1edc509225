// Scenes as libraries: `import "file.sdf"` (compiler/import.h), read through
// the driver's reader (compiler/input.h). Files are written to a fresh
// temporary folder per test; the compiler runs as the driver runs it, and the
// sdfc binary for the command line.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "input.h"
#include "test_util.h"

namespace sdf::test {
namespace {

namespace fs = std::filesystem;

class Import : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("sdfc_import_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& rel) const { return (dir_ / rel).string(); }
  void put(const std::string& rel, const std::string& text) const {
    fs::create_directories((dir_ / rel).parent_path());
    write_file(dir_ / rel, text);
  }
  // Compiles the file at rel as the driver does: its own reader, the main
  // file's identity, the -I folders given.
  Compilation build(const std::string& rel, std::vector<std::string> dirs = {}, CompileOptions options = {}) const {
    options.imports.search_dirs = std::move(dirs);
    options.imports.reader = read_import;
    options.imports.main_identity = file_identity(path(rel));
    return compile(path(rel), read_file(path(rel)), options);
  }
  static std::string rendered(const Compilation& c) { return render_all(*c.source, c.diags, false); }

  fs::path dir_;
};

// The same distance as the scene written out in one file.
void expect_same_field(const Compilation& c, const std::string& inline_text) {
  ASSERT_TRUE(c.scene) << render_all(*c.source, c.diags, false);
  Compilation ref = compile_ok(inline_text);
  ASSERT_TRUE(ref.scene);
  for (double x : {-2.0, -0.3, 0.0, 0.7, 1.9})
    for (bool dbl : {false, true})
      EXPECT_EQ(eval_at(*c.scene, x, 0.4 * x, 1 - x, dbl), eval_at(*ref.scene, x, 0.4 * x, 1 - x, dbl)) << x;
}

TEST_F(Import, BesideTheImportingFileAndNested) {
  put("lib/furniture.sdf", "import \"legs.sdf\"\nfn table(h) = union(box(vec3(1, 0.05, 1)), leg(h))\n");
  put("lib/legs.sdf", "fn leg(h) = translate(box(vec3(0.05, h, 0.05)), vec3(0.9, -h, 0.9))\n");
  put("room.sdf", "import \"lib/furniture.sdf\"\nscene = table(0.5)\n");
  Compilation c = build("room.sdf");
  EXPECT_TRUE(c.diags.all().empty()) << rendered(c);
  expect_same_field(c, "fn leg(h) = translate(box(vec3(0.05, h, 0.05)), vec3(0.9, -h, 0.9))\n"
                       "fn table(h) = union(box(vec3(1, 0.05, 1)), leg(h))\nscene = table(0.5)\n");
  EXPECT_EQ(c.source->file_count(), 3u);
}

TEST_F(Import, SearchPathInOrderAfterTheImportingFilesFolder) {
  put("a/shapes.sdf", "let s = sphere(1)\n");
  put("b/shapes.sdf", "let s = sphere(2)\n");
  put("main.sdf", "import \"shapes.sdf\"\nscene = s\n");
  Compilation none = build("main.sdf");
  ASSERT_EQ(diag_codes(none), std::vector<std::string>{"E0003"});
  // every place looked at is named, in order
  EXPECT_NE(rendered(none).find("looked for " + path("shapes.sdf") + " (add a folder"), std::string::npos) << rendered(none);
  Compilation ab = build("main.sdf", {path("a"), path("b")});
  expect_same_field(ab, "scene = sphere(1)\n");
  Compilation ba = build("main.sdf", {path("b"), path("a")});
  expect_same_field(ba, "scene = sphere(2)\n");
  put("shapes.sdf", "let s = sphere(3)\n");  // beside the importing file comes first
  expect_same_field(build("main.sdf", {path("a")}), "scene = sphere(3)\n");
  fs::remove(path("shapes.sdf"));
  fs::remove(path("a/shapes.sdf"));
  fs::remove(path("b/shapes.sdf"));
  Compilation gone = build("main.sdf", {path("a"), path("b")});
  ASSERT_EQ(diag_codes(gone), std::vector<std::string>{"E0003"});
  EXPECT_NE(rendered(gone).find("looked for " + path("shapes.sdf") + ", " + path("a/shapes.sdf") + " and " +
                                path("b/shapes.sdf")),
            std::string::npos)
      << rendered(gone);
}

TEST_F(Import, AbsolutePathIsReadAsItIs) {
  put("lib/ball.sdf", "let ball = sphere(0.5)\n");
  put("main.sdf", "import \"" + path("lib/ball.sdf") + "\"\nscene = ball\n");
  expect_same_field(build("main.sdf"), "scene = sphere(0.5)\n");
  put("main.sdf", "import \"" + path("nowhere.sdf") + "\"\nscene = sphere(1)\n");
  Compilation c = build("main.sdf", {path("lib")});
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0003"});
  EXPECT_EQ(rendered(c).find("-I DIR"), std::string::npos) << "no search path for an absolute path";
}

TEST_F(Import, DiamondIsLoadedOnce) {
  put("base.sdf", "let r = 0.25\n");
  put("left.sdf", "import \"base.sdf\"\nlet left = translate(sphere(r), vec3(-1, 0, 0))\n");
  put("right.sdf", "import \"base.sdf\"\nlet right = translate(sphere(r), vec3(1, 0, 0))\n");
  put("sub/up.sdf", "import \"../base.sdf\"\n");  // another path to the same file
  put("main.sdf", "import \"left.sdf\"\nimport \"right.sdf\"\nimport \"sub/up.sdf\"\nimport \"base.sdf\"\n"
                  "scene = union(left, right)\n");
  Compilation c = build("main.sdf");
  EXPECT_TRUE(c.diags.all().empty()) << rendered(c);
  EXPECT_EQ(c.source->file_count(), 5u) << "main, left, base, right, up: base once";
  expect_same_field(c, "scene = union(translate(sphere(0.25), vec3(-1, 0, 0)), translate(sphere(0.25), vec3(1, 0, 0)))\n");
}

TEST_F(Import, CycleIsLocatedWithItsChain) {
  put("a.sdf", "import \"b.sdf\"\nlet a = sphere(1)\n");
  put("b.sdf", "let b = sphere(2)\nimport \"a.sdf\"\n");
  put("main.sdf", "import \"a.sdf\"\nscene = union(a, b)\n");
  Compilation c = build("main.sdf");
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0005"}) << rendered(c);
  const Diagnostic& d = c.diags.all()[0];
  EXPECT_EQ(c.source->location(d.span.begin), path("b.sdf") + ":2:8") << "at the import that closes the cycle";
  EXPECT_EQ(d.message, "import cycle: " + path("a.sdf") + " imports " + path("b.sdf") + ", which imports " + path("a.sdf"));
  EXPECT_NE(rendered(c).find(" 2 | import \"a.sdf\""), std::string::npos) << rendered(c);

  put("self.sdf", "import \"self.sdf\"\nscene = sphere(1)\n");
  Compilation s = build("self.sdf");
  ASSERT_EQ(diag_codes(s), std::vector<std::string>{"E0005"});
  EXPECT_EQ(s.diags.all()[0].message, "import cycle: " + path("self.sdf") + " imports " + path("self.sdf"));
}

TEST_F(Import, ClashIsE0303WithANoteAtTheImport) {
  put("lib.sdf", "\nlet ball = sphere(0.5)\n");
  put("main.sdf", "import \"lib.sdf\"\nlet ball = sphere(2)\nscene = ball\n");
  Compilation c = build("main.sdf");
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0303"});
  std::string text = rendered(c);
  EXPECT_NE(text.find(path("main.sdf") + ":2:5: error[E0303]: 'ball' is already defined"), std::string::npos) << text;
  EXPECT_NE(text.find(path("lib.sdf") + ":2:5: note: the first definition is here\n 2 | let ball = sphere(0.5)"),
            std::string::npos) << text;
  EXPECT_NE(text.find(path("main.sdf") + ":1:8: note: it comes from " + path("lib.sdf") + ", imported here"),
            std::string::npos) << text;
  // and the other way round: a name of the main file that a later import defines again
  put("main.sdf", "let ball = sphere(2)\nimport \"lib.sdf\"\nscene = ball\n");
  Compilation d = build("main.sdf");
  ASSERT_EQ(diag_codes(d), std::vector<std::string>{"E0303"});
  EXPECT_NE(rendered(d).find(path("lib.sdf") + ":2:5: error[E0303]"), std::string::npos) << rendered(d);
}

TEST_F(Import, ErrorsInAnImportedFileNameItsFileAndLine) {
  put("lib/shapes.sdf", "// shapes\n\nlet x = spehre(1)\n");
  put("mid.sdf", "import \"lib/shapes.sdf\"\n");
  put("main.sdf", "import \"mid.sdf\"\nscene = x\n");
  Compilation c = build("main.sdf");
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0302"});
  EXPECT_EQ(rendered(c), path("lib/shapes.sdf") + ":3:9: error[E0302]: unknown function 'spehre' (did you mean 'sphere'?)\n"
                         " 3 | let x = spehre(1)\n"
                         "   |         ^^^^^^\n"
                         "  note: " + path("lib/shapes.sdf") + " is imported at " + path("mid.sdf") + ":1:8\n"
                         "  note: " + path("mid.sdf") + " is imported at " + path("main.sdf") + ":1:8\n");
  // lexical and syntax errors in a file named *.sdf are located in the file too
  for (auto [text, id, where] : {std::tuple{"let y = 1\nlet x = 2 # 3\n", "E0101", ":2:11"},
                                 std::tuple{"let x = 1\n\nlet y = )\n", "E0201", ":3:9"}}) {
    put("lib/shapes.sdf", text);
    Compilation e = build("main.sdf");
    ASSERT_FALSE(e.diags.all().empty()) << text;
    EXPECT_EQ(diag_info(e.diags.all()[0].id).code, std::string(id)) << rendered(e);
    EXPECT_EQ(c.source->location(0), path("main.sdf") + ":1:1");
    EXPECT_EQ(e.source->location(e.diags.all()[0].span.begin), path("lib/shapes.sdf") + where) << rendered(e);
  }
}

// A file that is not a scene (not UTF-8 text named *.sdf, and it does not
// parse) is named with its first error's place, and none of its text shown.
TEST_F(Import, AFileThatIsNotASceneIsNamedNotQuoted) {
  const std::string secret = "root:$6$Kx9fQ2:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n";
  put("shadow", secret);
  put("notes.txt", "hello world\n");
  put("blob.sdf", std::string("let k = 1\n\0\x01\x02", 13));
  put("latin1.sdf", "let k = 1 // caf\xE9\n");
  struct Case { std::string file, first; };
  for (const Case& k : {Case{"shadow", path("shadow") + ":1:"}, Case{"notes.txt", path("notes.txt") + ":1:"},
                        Case{"blob.sdf", path("blob.sdf") + ":2:1"}, Case{"latin1.sdf", path("latin1.sdf") + ":1:17"}}) {
    put("main.sdf", "\nimport \"" + k.file + "\"\nscene = sphere(1)\n");
    Compilation c = build("main.sdf");
    ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0008"}) << k.file << "\n" << rendered(c);
    const Diagnostic& d = c.diags.all()[0];
    EXPECT_EQ(c.source->location(d.span.begin), path("main.sdf") + ":2:8") << "at the import";
    EXPECT_NE(d.message.find("'" + path(k.file) + "' is not a scene: its first error is E0"), std::string::npos) << d.message;
    EXPECT_NE(d.message.find(" at " + k.first), std::string::npos) << d.message;
    std::string text = rendered(c);
    for (size_t at; (at = text.find(dir_.string())) != std::string::npos;) text.erase(at, dir_.string().size());
    EXPECT_EQ(text.find(" 1 | "), std::string::npos) << "no line of the file: " << text;
    for (const char* part : {"Kx9fQ2", "root", "daemon", "hello", "let k"}) EXPECT_EQ(text.find(part), std::string::npos) << text;
  }
  // text that parses is a scene whatever its name; a scene file's errors are quoted
  put("shapes.txt", "let ball = sphere(1)\n");
  put("main.sdf", "import \"shapes.txt\"\nscene = ball\n");
  expect_same_field(build("main.sdf"), "scene = sphere(1)\n");
  put("typo.sdf", "let ball = sphere(1\n");
  put("main.sdf", "import \"typo.sdf\"\nscene = ball\n");
  Compilation typo = build("main.sdf");
  ASSERT_FALSE(typo.diags.all().empty());
  EXPECT_NE(rendered(typo).find(" 1 | let ball = sphere(1"), std::string::npos) << rendered(typo);
}

TEST_F(Import, ALibrarysSceneAndSettingsStayBehindItsMaterialsComeAlong) {
  put("lib.sdf", "material wood { color = vec3(0.6, 0.4, 0.2) }\ncamera { fov = 30 }\nbackground { color = vec3(1, 0, 0) }\n"
                 "let seat = box(vec3(1, 0.1, 1))\nscene = sphere(10)\n");
  put("main.sdf", "import \"lib.sdf\"\ncamera { fov = 40 }\nscene = paint(seat, wood)\n");
  Compilation c = build("main.sdf");
  EXPECT_TRUE(c.diags.all().empty()) << rendered(c);
  expect_same_field(c, "scene = box(vec3(1, 0.1, 1))\n");
  ASSERT_TRUE(c.scene);
  EXPECT_NE(c.scene->find_root("material.color"), nullptr) << "the imported material paints the scene";
}

TEST_F(Import, UnusedImportedDefinitionsAreNotWarnedAbout) {
  put("lib.sdf", "let a = sphere(1)\nlet b = sphere(2)\nfn c(r) = sphere(r)\n");
  put("main.sdf", "import \"lib.sdf\"\nlet mine = sphere(3)\nscene = a\n");
  Compilation c = build("main.sdf");
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"W0002"}) << rendered(c);
  EXPECT_EQ(c.diags.all()[0].message, "let 'mine' is never used");
}

TEST_F(Import, FilesThatAreNotRegularAreRefusedWithoutReading) {
  put("lib/keep.sdf", "let k = 1\n");
  ASSERT_EQ(::mkfifo(path("pipe.sdf").c_str(), 0600), 0);
  put("main.sdf", "import \"pipe.sdf\"\nimport \"/dev/zero\"\nimport \"lib\"\nscene = sphere(1)\n");
  Compilation c = build("main.sdf");  // a FIFO with no writer would block an open() for reading
  ASSERT_EQ(diag_codes(c), (std::vector<std::string>{"E0004", "E0004", "E0004"})) << rendered(c);
  std::string text = rendered(c);
  for (const char* what : {"it is a FIFO", "it is a device", "it is a folder"}) EXPECT_NE(text.find(what), std::string::npos) << text;
}

TEST_F(Import, StringsAndPathsAreChecked) {
  struct Case { std::string text; std::vector<std::string> ids; };
  for (const Case& k : {Case{"import \"a\\b.sdf\"\n", {"E0231"}}, Case{"import \"lib.sdf\n", {"E0230"}},
                        Case{"import \"lib.sdf", {"E0230"}}, Case{"import \"\"\n", {"E0232"}},
                        Case{"import lib\n", {"E0201"}}, Case{"import \"a\tb\"\n", {"E0231"}},
                        Case{"let x = { import \"lib.sdf\"\n1 }\n", {"E0201", "E0201"}}}) {
    put("main.sdf", k.text + "scene = sphere(1)\n");
    Compilation c = build("main.sdf");
    EXPECT_EQ(diag_codes(c), k.ids) << k.text << "\n" << rendered(c);
  }
  // a compilation given no reader reads no file
  Compilation c = compile("main.sdf", "import \"lib.sdf\"\nscene = sphere(1)\n");
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0232"});
  // UTF-8 in a path is read as written
  put("café.sdf", "let k = sphere(1)\n");
  put("main.sdf", "import \"café.sdf\"\nscene = k\n");
  expect_same_field(build("main.sdf"), "scene = sphere(1)\n");
}

// A reader confined to roots (input.h confined_import_reader): what is
// inside them, by name and with links resolved, and nothing else.
TEST_F(Import, AConfinedReaderReadsOnlyInsideItsRoots) {
  put("root/lib/ball.sdf", "let ball = sphere(0.5)\n");
  put("outside/secret.sdf", "let ball = sphere(7)\n");  // a scene: only the rule keeps it out
  fs::create_directory_symlink(path("outside"), path("root/out"));
  fs::create_symlink(path("outside/secret.sdf"), path("root/secret.sdf"));
  fs::create_symlink(path("root/lib/ball.sdf"), path("root/inner.sdf"));
  fs::create_directory_symlink(path("root"), path("rootlink"));
  auto confined = [&](const std::string& main_rel, const std::string& import, std::vector<std::string> roots) {
    put(main_rel, "import \"" + import + "\"\nscene = ball\n");
    CompileOptions o;
    o.imports.reader = confined_import_reader(roots);
    return compile(path(main_rel), read_file(path(main_rel)), o);
  };
  const std::vector<std::string> root{path("root")};
  expect_same_field(confined("root/main.sdf", "lib/ball.sdf", root), "scene = sphere(0.5)\n");
  expect_same_field(confined("root/main.sdf", path("root/lib/ball.sdf"), root), "scene = sphere(0.5)\n");
  expect_same_field(confined("root/main.sdf", "inner.sdf", root), "scene = sphere(0.5)\n");  // a link that stays inside
  expect_same_field(confined("root/main.sdf", "lib/../lib/ball.sdf", root), "scene = sphere(0.5)\n");
  // the root named through a link, and the scene's path through it too
  expect_same_field(confined("rootlink/main.sdf", "lib/ball.sdf", {path("rootlink")}), "scene = sphere(0.5)\n");
  // a path that reaches the root only through a link outside it is outside: nothing there is looked at
  EXPECT_EQ(diag_codes(confined("rootlink/main.sdf", "lib/ball.sdf", root)), std::vector<std::string>{"E0007"});
  for (const std::string& bad : {std::string("../outside/secret.sdf"), path("outside/secret.sdf"), std::string("secret.sdf"),
                                 std::string("out/secret.sdf"), std::string("lib/../../outside/secret.sdf"), std::string("/etc/passwd")}) {
    Compilation c = confined("root/main.sdf", bad, root);
    ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0007"}) << bad << "\n" << rendered(c);
    EXPECT_EQ(c.source->location(c.diags.all()[0].span.begin), path("root/main.sdf") + ":1:8");
    EXPECT_NE(c.diags.all()[0].message.find("leads outside the folders this compilation may import from"), std::string::npos);
    EXPECT_EQ(c.source->file_count(), 1u) << "nothing read";
  }
  EXPECT_EQ(diag_codes(confined("root/main.sdf", "lib/none.sdf", root)), std::vector<std::string>{"E0003"});
  EXPECT_EQ(diag_codes(confined("root/main.sdf", "lib", root)), std::vector<std::string>{"E0004"});
  ASSERT_EQ(::mkfifo(path("root/pipe.sdf").c_str(), 0600), 0);
  EXPECT_EQ(diag_codes(confined("root/main.sdf", "pipe.sdf", root)), std::vector<std::string>{"E0004"}) << "not opened";
  // no root, or one that does not exist, holds nothing
  EXPECT_EQ(diag_codes(confined("root/main.sdf", "lib/ball.sdf", {})), std::vector<std::string>{"E0007"});
  EXPECT_EQ(diag_codes(confined("root/main.sdf", "lib/ball.sdf", {path("nowhere")})), std::vector<std::string>{"E0007"});
}

// The system would read only the part of a path before a NUL byte.
TEST_F(Import, APathWithANulByteIsRefusedUnread) {
  put("lib.sdf", "let k = 1\n");
  std::string nul = path("lib.sdf") + std::string("\0.txt", 5);
  for (const ImportReader& reader : {ImportReader(read_import), confined_import_reader({dir_.string()})}) {
    ImportedFile f = reader(nul, 1000);
    EXPECT_EQ(f.status, ImportedFile::Status::Unreadable);
    EXPECT_EQ(f.why, "the path holds a NUL byte");
    EXPECT_TRUE(f.text.empty());
    EXPECT_EQ(reader(path("lib.sdf"), 1000).text, "let k = 1\n");
  }
  std::string text, why;
  EXPECT_FALSE(read_input(nul, 1000, text, why));
  EXPECT_EQ(why, "the path holds a NUL byte");
}

// A main text that is no file's looks for its relative imports only in the
// search folders, never beside its name.
TEST_F(Import, ATextOfNoFileImportsOnlyFromTheSearchFolders) {
  put("inc/ball.sdf", "let ball = sphere(0.5)\n");
  put("ball.sdf", "let ball = sphere(9)\n");
  CompileOptions o;
  o.imports.reader = read_import;
  o.imports.main_has_folder = false;
  Compilation none = compile(path("main.sdf"), "import \"ball.sdf\"\nscene = ball\n", o);
  ASSERT_EQ(diag_codes(none), std::vector<std::string>{"E0003"});
  EXPECT_NE(none.diags.all()[0].message.find("no folder of its own"), std::string::npos) << none.diags.all()[0].message;
  o.imports.search_dirs = {path("inc")};
  expect_same_field(compile(path("main.sdf"), "import \"ball.sdf\"\nscene = ball\n", o), "scene = sphere(0.5)\n");
}

// Each limit just under (compiles) and just over (E0006 or E0002 at the import).
TEST_F(Import, LimitsOnFilesDepthAndSize) {
  CompileOptions small;
  small.imports.max_files = 3;
  small.imports.max_depth = 3;
  small.imports.max_total_bytes = 100;
  auto chain = [&](int n) {  // main -> f1 -> ... -> fn: n files, the last at depth n
    for (int i = 1; i <= n; ++i)
      put("f" + std::to_string(i) + ".sdf", i < n ? "import \"f" + std::to_string(i + 1) + ".sdf\"\n" : "let k = 1\n");
    put("main.sdf", "import \"f1.sdf\"\nscene = sphere(k)\n");
  };
  chain(3);
  EXPECT_TRUE(build("main.sdf", {}, small).diags.all().empty());
  chain(4);
  EXPECT_EQ(diag_codes(build("main.sdf", {}, small)), std::vector<std::string>{"E0006"});
  fs::remove_all(dir_);
  auto siblings = [&](int n) {
    std::string main;
    for (int i = 1; i <= n; ++i) {
      put("s" + std::to_string(i) + ".sdf", "let k" + std::to_string(i) + " = 1\n");
      main += "import \"s" + std::to_string(i) + ".sdf\"\n";
    }
    put("main.sdf", main + "scene = sphere(k1)\n");
  };
  siblings(3);
  EXPECT_TRUE(build("main.sdf", {}, small).diags.all().empty());
  siblings(4);
  Compilation over = build("main.sdf", {}, small);
  ASSERT_EQ(diag_codes(over), std::vector<std::string>{"E0006"});
  EXPECT_EQ(over.source->location(over.diags.all()[0].span.begin), path("main.sdf") + ":4:8");
  fs::remove_all(dir_);
  small.max_source_bytes = 60;
  put("big.sdf", "let k = 1" + std::string(60 - 10, ' ') + "\n");  // 60 bytes: the limit
  put("main.sdf", "import \"big.sdf\"\nscene = sphere(k)\n");
  EXPECT_TRUE(build("main.sdf", {}, small).diags.all().empty());
  put("big.sdf", "let k = 1" + std::string(61 - 10, ' ') + "\n");
  EXPECT_EQ(diag_codes(build("main.sdf", {}, small)), std::vector<std::string>{"E0002"});
  put("big.sdf", "let k = 1" + std::string(50 - 10, ' ') + "\n");  // 50 + 50 bytes: the total limit
  put("big2.sdf", "let j = 1" + std::string(50 - 10, ' ') + "\n");
  put("main.sdf", "import \"big.sdf\"\nimport \"big2.sdf\"\nscene = sphere(k + j)\n");
  EXPECT_TRUE(build("main.sdf", {}, small).diags.all().empty());
  put("big2.sdf", "let j = 1" + std::string(51 - 10, ' ') + "\n");
  EXPECT_EQ(diag_codes(build("main.sdf", {}, small)), std::vector<std::string>{"E0006"});
}

TEST_F(Import, DefaultLimitsHoldAChainAndAFanOfFiles) {
  CompileOptions o;
  for (int i = 1; i <= o.imports.max_depth; ++i)
    put("d" + std::to_string(i) + ".sdf", i < o.imports.max_depth ? "import \"d" + std::to_string(i + 1) + ".sdf\"\n" : "let k = 1\n");
  put("main.sdf", "import \"d1.sdf\"\nscene = sphere(k)\n");
  EXPECT_TRUE(build("main.sdf").diags.all().empty()) << rendered(build("main.sdf"));
  put("d" + std::to_string(o.imports.max_depth) + ".sdf", "import \"last.sdf\"\n");
  put("last.sdf", "let k = 1\n");
  EXPECT_EQ(diag_codes(build("main.sdf")), std::vector<std::string>{"E0006"});
}

// ---- The command line.

TEST_F(Import, CheckEvalAndDumpTakeTheSearchPath) {
  put("inc/lib.sdf", "let ball = sphere(0.5)\n");
  put("main.sdf", "import \"lib.sdf\"\nscene = ball\n");
  EXPECT_EQ(run_sdfc("check " + path("main.sdf")), 1);
  EXPECT_EQ(run_sdfc("check -I " + path("inc") + " " + path("main.sdf")), 0);
  EXPECT_EQ(run_sdfc("check " + path("main.sdf") + " --import-dir " + path("inc")), 0);
  EXPECT_EQ(run_sdfc("check -I " + path("nowhere") + " " + path("main.sdf")), 2) << "a folder that is not there";
  std::string out, err;
  EXPECT_EQ(run_sdfc("eval -I " + path("inc") + " --double " + path("main.sdf") + " --at 2,0,0", &out, &err), 0) << err;
  EXPECT_EQ(out, "1.5\n");
  EXPECT_EQ(run_sdfc("dump --stage ast -I " + path("inc") + " " + path("main.sdf"), &out), 0);
  EXPECT_NE(out.find("let ball @" + path("inc/lib.sdf") + ":1:5"), std::string::npos) << out;
  for (const char* cmd : {"glsl", "render", "trace", "probe", "audit", "tradeoff"}) {
    EXPECT_EQ(run_sdfc(std::string(cmd) + " --help", &out), 0) << cmd;
    EXPECT_NE(out.find("-I,--import-dir"), std::string::npos) << cmd;
  }
  // trace names the expression of each step in the file it is written in
  EXPECT_EQ(run_sdfc("trace -I " + path("inc") + " " + path("main.sdf") + " --pixel 10,10 --size 20x20", &out, &err), 0) << err;
  EXPECT_NE(out.find("at " + path("inc/lib.sdf") + ":1:12 'sphere(0.5)'"), std::string::npos) << out;
  put("bad.sdf", "import \"lib.sdf\"\nscene = ball\nlet x = spehre(1)\n");
  EXPECT_EQ(run_sdfc("check -I " + path("inc") + " " + path("bad.sdf"), nullptr, &err), 1);
  EXPECT_NE(err.find("E0302"), std::string::npos) << err;
}

TEST_F(Import, GpuRenderOfASceneImportingALibraryIsTheInlinedScenes) {
  put("lib/table.sdf", "fn table(h) = union(box(vec3(1, 0.05, 1)), translate(box(vec3(0.05, h, 0.05)), vec3(0.9, -h, 0.9)))\n"
                       "material wood { color = vec3(0.6, 0.4, 0.2) }\n");
  put("room.sdf", "import \"lib/table.sdf\"\nscene = paint(table(0.5), wood)\n");
  put("inline.sdf", "fn table(h) = union(box(vec3(1, 0.05, 1)), translate(box(vec3(0.05, h, 0.05)), vec3(0.9, -h, 0.9)))\n"
                    "material wood { color = vec3(0.6, 0.4, 0.2) }\nscene = paint(table(0.5), wood)\n");
  std::string err;
  ASSERT_EQ(run_sdfc("render " + path("room.sdf") + " --size 48x27 -o " + path("a.png"), nullptr, &err), 0) << err;
  ASSERT_EQ(run_sdfc("render " + path("inline.sdf") + " --size 48x27 -o " + path("b.png"), nullptr, &err), 0) << err;
  std::string a = read_file(path("a.png")), b = read_file(path("b.png"));
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b) << "the same field, the same shader, the same pixels";
}

}  // namespace
}  // namespace sdf::test
