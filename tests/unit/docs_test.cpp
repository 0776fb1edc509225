// The README is a front page and docs/ holds the rest: the README stays short,
// its first scene checks and renders a picture with nothing but the
// defaults, its table of contents reaches every page of docs/, its commands
// at a glance name every command of the driver's table, and every relative
// link and image of these pages names a file that exists (and a heading of
// it, by GitHub's anchor rule, where it names one).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>
#include <regex>
#include <set>
#include <sstream>
#include <string_view>

#include "commands.h"
#include "test_util.h"

namespace sdf::test {
namespace {

namespace fs = std::filesystem;

// The subcommands of driver/commands.h's table, read at compile time (the
// test links none of the commands themselves).
constexpr auto kCommandNames = [] {
  std::array<std::string_view, std::size(driver::kCommands)> names{};
  for (size_t i = 0; i < names.size(); ++i) names[i] = driver::kCommands[i].name;
  return names;
}();

std::string readme() { return read_file(source_dir() + "/README.md"); }

// The text of the section under "## TITLE", up to the next "## " heading.
std::string section(const std::string& text, const std::string& title) {
  size_t at = text.find("\n## " + title + "\n");
  EXPECT_NE(at, std::string::npos) << "no section '" << title << "'";
  if (at == std::string::npos) return "";
  size_t end = text.find("\n## ", at + 1);
  return text.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

// The lines of a Markdown text outside its ``` fences.
std::vector<std::string> prose_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  bool fence = false;
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("```")) fence = !fence;
    else if (!fence) lines.push_back(line);
  }
  return lines;
}

// GitHub's anchor of a heading: lower case, spaces to hyphens, punctuation
// other than '-' and '_' dropped (non-ASCII letters kept as they are).
std::string slug(const std::string& heading) {
  std::string s;
  for (unsigned char c : heading) {
    if (std::isalnum(c) || c == '-' || c == '_' || c >= 0x80) s += static_cast<char>(std::tolower(c));
    else if (c == ' ') s += '-';
  }
  return s;
}

// The anchors of a page's headings; a repeated one gets -1, -2, ... as on GitHub.
std::set<std::string> anchors(const std::string& text) {
  std::set<std::string> out;
  std::regex heading(R"(^#+ +(.*?) *$)");
  for (const std::string& line : prose_lines(text)) {
    std::smatch m;
    if (!std::regex_match(line, m, heading)) continue;
    std::string a = slug(m[1]);
    for (int n = 1; out.contains(a); ++n) a = slug(m[1]) + "-" + std::to_string(n);
    out.insert(a);
  }
  return out;
}

// The targets of a page's links and images, outside fences and code spans.
std::vector<std::string> link_targets(const std::string& text) {
  std::vector<std::string> out;
  std::regex code("`[^`]*`"), link(R"(\]\(([^)\s]+)\))");
  for (const std::string& line : prose_lines(text)) {
    std::string plain = std::regex_replace(line, code, "");
    for (std::sregex_iterator it(plain.begin(), plain.end(), link), end; it != end; ++it) out.push_back((*it)[1]);
  }
  return out;
}

// What is wrong with one relative link of the page at `page`, or "".
std::string broken(const fs::path& page, const std::string& target) {
  size_t hash = target.find('#');
  std::string path = target.substr(0, hash), anchor = hash == std::string::npos ? "" : target.substr(hash + 1);
  fs::path file = path.empty() ? page : page.parent_path() / path;
  if (!fs::exists(file)) return "no such file";
  if (anchor.empty()) return "";
  if (file.extension() != ".md") return "an anchor into a file that is not Markdown";
  return anchors(read_file(file)).contains(anchor) ? "" : "no heading with the anchor #" + anchor;
}

// The front page and every page under docs/ (not the generated reports in
// docs/tradeoff/*/).
std::vector<fs::path> pages() {
  std::vector<fs::path> out{fs::path(source_dir()) / "README.md"};
  for (const fs::directory_entry& e : fs::directory_iterator(fs::path(source_dir()) / "docs"))
    if (e.path().extension() == ".md") out.push_back(e.path());
  std::sort(out.begin() + 1, out.end());
  return out;
}

TEST(Docs, ReadmeIsAFrontPage) {
  std::string text = readme();
  EXPECT_LE(std::count(text.begin(), text.end(), '\n'), 300) << "README.md is a front page: move the detail to docs/";
}

TEST(Docs, EveryRelativeLinkAndImageResolves) {
  size_t checked = 0;
  for (const fs::path& page : pages()) {
    for (const std::string& target : link_targets(read_file(page))) {
      if (std::regex_search(target, std::regex("^[a-z]+:"))) continue;  // https:, mailto:
      ++checked;
      std::string why = broken(page, target);
      EXPECT_EQ(why, "") << page.filename().string() << ": (" << target << ")";
    }
  }
  EXPECT_GT(checked, 50u);  // the pages do link; a parser that finds none fails here
}

TEST(Docs, AnchorsFollowGitHubsRule) {
  std::set<std::string> a = anchors("# Views (`settings.view`)\n## Speed against accuracy: `sdfc tradeoff`\n```\n# no\n```\n## A\n## A\n");
  EXPECT_EQ(a, (std::set<std::string>{"views-settingsview", "speed-against-accuracy-sdfc-tradeoff", "a", "a-1"}));
  EXPECT_EQ(link_targets("see [x](a.md#b), `[y](c.md)`, ![](d.png)\n```\n[z](e.md)\n```\n"),
            (std::vector<std::string>{"a.md#b", "d.png"}));
}

TEST(Docs, TheContentsReachEveryPage) {
  std::string contents = section(readme(), "Contents");
  for (const fs::path& page : pages()) {
    if (page.filename() == "README.md") continue;
    std::string link = "](docs/" + page.filename().string() + ")";
    EXPECT_NE(contents.find(link), std::string::npos) << page.filename().string() << " is not in the README's contents";
  }
}

TEST(Docs, CommandsAtAGlanceNameEveryCommand) {
  std::string glance = section(readme(), "Commands at a glance");
  std::set<std::string> known(kCommandNames.begin(), kCommandNames.end());
  for (std::string_view name : kCommandNames) {
    std::string row = "| `sdfc " + std::string(name);
    bool listed = glance.find(row + " ") != std::string::npos || glance.find(row + "`") != std::string::npos;
    EXPECT_TRUE(listed) << "sdfc " << name << " is not in the README's commands at a glance";
  }
  std::regex row(R"(^\| `sdfc ([a-z]+))");
  for (const std::string& line : prose_lines(glance)) {
    std::smatch m;
    if (std::regex_search(line, m, row)) {
      EXPECT_TRUE(known.contains(m[1])) << "no command " << m[1];
    }
  }
}

// The first scene is docs/first.sdf, word for word; it checks with no
// diagnostic and renders, with no camera, light or material of its own, a
// picture whose centre is the scene, not sky.
TEST(Docs, TheFirstSceneChecksAndRenders) {
  std::string text = readme();
  size_t at = text.find("\n```sdf\n");
  ASSERT_NE(at, std::string::npos) << "the README has no ```sdf block";
  at += 8;
  std::string scene = text.substr(at, text.find("\n```", at) - at + 1);
  EXPECT_LE(std::count(scene.begin(), scene.end(), '\n'), 5) << scene;
  EXPECT_EQ(scene, read_file(source_dir() + "/docs/first.sdf"));
  EXPECT_TRUE(diag_codes(compile_ok(scene, "first.sdf")).empty());
  TempDir dir("docs");
  write_file(dir / "first.sdf", scene);
  std::string err;
  ASSERT_EQ(run_sdfc("render " + (dir / "first.sdf") + " --backend cpu --size 160x90 -o " + (dir / "first.png"), nullptr, &err), 0) << err;
  std::optional<Image> png = read_png(dir / "first.png");
  ASSERT_TRUE(png);
  auto pixel = [&](int x, int y) { return &png->rgba[4 * (static_cast<size_t>(y) * png->width + x)]; };
  const uint8_t *sky = pixel(0, 0), *centre = pixel(png->width / 2, png->height / 2);
  int differs = 0;
  for (int c = 0; c < 3; ++c) differs = std::max(differs, std::abs(int(sky[c]) - int(centre[c])));
  EXPECT_GT(differs, 24) << "the centre of the first scene's picture is the colour of the sky";
}

}  // namespace
}  // namespace sdf::test
