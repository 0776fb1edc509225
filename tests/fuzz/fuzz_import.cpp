// Fuzz target: the import resolver (compiler/import.h), through the public
// compile entry. The input is a small file tree: the main file, then files
// each introduced by a line "%% PATH" (a PATH ending in '/' is a folder, one
// starting with '!' a file that cannot be read). The reader looks PATH up
// after lexical normalisation, which is also its identity, so `a/../b.sdf`
// and `b.sdf` are one file; "inc" is the search folder. A finding is a crash,
// a hang or a sanitizer report, a scene given despite an error, or a
// diagnostic whose text or JSON cannot be rendered. The reader is the one
// point of contact with the resolver's API: adapt `tree_reader` when it changes.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "compile.h"

namespace {

using Tree = std::map<std::string, std::string>;

std::string normal(const std::string& path) { return std::filesystem::path(path).lexically_normal().string(); }

Tree parse_tree(std::string_view input, std::string& main) {
  Tree tree;
  std::string* into = &main;
  size_t pos = 0;
  while (pos < input.size()) {
    size_t end = input.find('\n', pos);
    if (end == std::string_view::npos) end = input.size();
    std::string_view line = input.substr(pos, end - pos);
    pos = end + 1;
    if (line.starts_with("%% ") && line.size() > 3) {
      into = &tree[std::string(line.substr(3))];
      continue;
    }
    into->append(line);
    into->push_back('\n');
  }
  return tree;
}

sdf::ImportReader tree_reader(const Tree& tree) {
  return [&tree](const std::string& path, size_t max_bytes) {
    sdf::ImportedFile f;
    for (const auto& [name, text] : tree) {
      std::string plain = name.front() == '!' ? name.substr(1) : name;
      bool folder = plain.ends_with('/');
      if (folder) plain.pop_back();
      if (plain.empty() || normal(plain) != normal(path)) continue;
      if (folder) return sdf::ImportedFile{.status = sdf::ImportedFile::Status::NotRegular, .why = "a folder"};
      if (name.front() == '!')
        return sdf::ImportedFile{.status = sdf::ImportedFile::Status::Unreadable, .why = "Permission denied"};
      f = {.status = sdf::ImportedFile::Status::Ok, .identity = normal(plain), .text = text.substr(0, max_bytes + 1)};
      return f;
    }
    return f;  // Missing
  };
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string main;
  Tree tree = parse_tree(std::string_view(reinterpret_cast<const char*>(data), size), main);
  sdf::CompileOptions options;
  options.imports = {.search_dirs = {"inc"}, .reader = tree_reader(tree), .main_identity = "main.sdf"};
  sdf::Compilation c = sdf::compile("main.sdf", main, options);
  if (c.scene && c.diags.has_errors()) {
    std::fprintf(stderr, "a scene despite errors\n");
    std::abort();
  }
  std::string text = sdf::render_all(*c.source, c.diags, false);
  std::string json = sdf::render_all_json(*c.source, c.diags);
  if (c.diags.has_errors() && (text.empty() || json.empty())) {
    std::fprintf(stderr, "errors that render to nothing\n");
    std::abort();
  }
  return 0;
}
