#include "import.h"

#include <algorithm>
#include <optional>
#include <set>

namespace sdf {
namespace {

using ast::Stmt;
using ast::StmtKind;

// The folder of a file name as the user gave it ("" for the current one).
std::string folder_of(const std::string& name) {
  size_t slash = name.rfind('/');
  if (slash == std::string::npos) return "";
  return slash == 0 ? "/" : name.substr(0, slash);
}

std::string joined(const std::string& dir, const std::string& path) {
  if (dir.empty()) return path;
  return dir.back() == '/' ? dir + path : dir + "/" + path;
}

// What an import brings: definitions and materials, not the scene or the
// other settings blocks.
bool brought(const Stmt& s) {
  switch (s.kind) {
    case StmtKind::Param: case StmtKind::Fn: case StmtKind::Let: return true;
    case StmtKind::Block: return s.name == "material";
    case StmtKind::Scene: case StmtKind::Import: return false;
  }
  return false;
}

struct Frame {
  std::string identity;
  std::string name;
};

class Loader {
 public:
  Loader(Source& src, DiagSink& sink, const ImportOptions& options, const FileLimits& limits)
      : src_(src), sink_(sink), opt_(options), limits_(limits) {
    chain_.push_back({options.main_identity.empty() ? src.name() : options.main_identity, src.name()});
  }

  // Replaces the imports of one file's program, found in folder dir.
  void resolve(ast::Program& prog, const std::optional<std::string>& dir) {
    std::vector<Stmt> out;
    for (Stmt& s : prog.stmts) {
      if (s.kind != StmtKind::Import) out.push_back(std::move(s));
      else if (!sink_.stopped()) bring(s, dir, out);
    }
    prog.stmts = std::move(out);
  }

 private:
  struct Found {
    std::string path;
    ImportedFile file;
    std::string identity;  // the reader's, else the path
  };

  void error(DiagId id, const Stmt& imp, std::string message) { sink_.report(id, imp.name_span, std::move(message)); }

  void bring(const Stmt& imp, const std::optional<std::string>& dir, std::vector<Stmt>& out) {
    if (imp.name.empty()) return error(DiagId::E0232, imp, "an empty path: write the file to import, as in 'import \"shapes.sdf\"'");
    if (!opt_.reader) return error(DiagId::E0232, imp, "this compilation reads no files, so it cannot import '" + imp.name + "'");
    Found f;
    if (!find(imp, dir, f) || !admitted(imp, f)) return;
    size_t index = 0;
    if (!src_.add_file(f.path, std::move(f.file.text), imp.name_span, index))
      return error(DiagId::E0006, imp, "the imported files are too large all together");
    ast::Program prog;
    if (!parse_file(imp, index, prog)) return;
    chain_.push_back({f.identity, f.path});
    resolve(prog, folder_of(f.path));
    chain_.pop_back();
    for (Stmt& s : prog.stmts)
      if (brought(s)) out.push_back(std::move(s));
  }

  // The places looked at, in order: beside the importing file (dir, none for
  // a main text that is no file's), then each search folder; an absolute path
  // only as it is.
  std::vector<std::string> places(const std::string& path, const std::optional<std::string>& dir) const {
    if (path.front() == '/') return {path};
    std::vector<std::string> out;
    if (dir) out.push_back(joined(*dir, path));
    for (const std::string& d : opt_.search_dirs) out.push_back(joined(d, path));
    return out;
  }

  bool find(const Stmt& imp, const std::optional<std::string>& dir, Found& f) {
    std::vector<std::string> looked = places(imp.name, dir);
    for (const std::string& p : looked) {
      f = {.path = p, .file = opt_.reader(p, limits_.max_source_bytes), .identity = {}};
      switch (f.file.status) {
        case ImportedFile::Status::Ok:
          f.identity = f.file.identity.empty() ? p : f.file.identity;
          return true;
        case ImportedFile::Status::Missing: continue;
        case ImportedFile::Status::NotRegular:
          error(DiagId::E0004, imp, "cannot import '" + p + "': it is " + f.file.why + ", not a scene file");
          return false;
        case ImportedFile::Status::Unreadable:
          error(DiagId::E0004, imp, "cannot read '" + p + "': " + f.file.why);
          return false;
        case ImportedFile::Status::Outside:
          error(DiagId::E0007, imp, "cannot import '" + p + "': " + f.file.why);
          return false;
      }
    }
    if (looked.empty()) {
      error(DiagId::E0003, imp, "cannot find '" + imp.name + "': a text compiled from no file has no folder of its own, "
                                "and no folder to import from was given");
      return false;
    }
    std::string list;
    for (size_t i = 0; i < looked.size(); ++i)
      list += (i == 0 ? "" : i + 1 == looked.size() ? " and " : ", ") + looked[i];
    std::string hint = imp.name.front() == '/' ? "" : " (add a folder to search with -I DIR)";
    error(DiagId::E0003, imp, "cannot find '" + imp.name + "': looked for " + list + hint);
    return false;
  }

  // A cycle, a file loaded already, and the limits.
  bool admitted(const Stmt& imp, const Found& f) {
    auto in_chain = std::find_if(chain_.begin(), chain_.end(), [&](const Frame& fr) { return fr.identity == f.identity; });
    if (in_chain != chain_.end()) {
      std::string text = in_chain->name;
      for (auto it = in_chain + 1; it != chain_.end(); ++it) text += (it == in_chain + 1 ? " imports " : ", which imports ") + it->name;
      text += (in_chain + 1 == chain_.end() ? " imports " : ", which imports ") + f.path;
      error(DiagId::E0005, imp, "import cycle: " + text);
      return false;
    }
    if (!loaded_.insert(f.identity).second) return false;  // loaded once: its definitions are in already
    if (f.file.text.size() > limits_.max_source_bytes) {
      error(DiagId::E0002, imp, "'" + f.path + "' is longer than " + std::to_string(limits_.max_source_bytes) +
                                    " bytes; the source size limit is " + std::to_string(limits_.max_source_bytes) + " bytes");
      return false;
    }
    if (static_cast<int>(chain_.size()) > opt_.max_depth) {
      error(DiagId::E0006, imp, "imports nested more than " + std::to_string(opt_.max_depth) +
                                    " deep; the limit on import depth is " + std::to_string(opt_.max_depth));
      return false;
    }
    if (++files_ > opt_.max_files) {
      error(DiagId::E0006, imp, "more than " + std::to_string(opt_.max_files) +
                                    " imported files; the limit on imported files is " + std::to_string(opt_.max_files));
      return false;
    }
    total_bytes_ += f.file.text.size();
    if (total_bytes_ > opt_.max_total_bytes) {
      error(DiagId::E0006, imp, "the imported files pass " + std::to_string(opt_.max_total_bytes) +
                                    " bytes all together; the limit on their total size is " +
                                    std::to_string(opt_.max_total_bytes) + " bytes");
      return false;
    }
    return true;
  }

  // Checks, lexes and parses file index. An imported file's lines are shown
  // only when it is a scene: diagnostics in a file that is not UTF-8 text
  // named *.sdf, and that does not lex and parse, are one E0008 at the
  // import, naming the file and its first error's place, never its text.
  bool parse_file(const Stmt& imp, size_t index, ast::Program& prog) {
    DiagSink found = read_text(index, prog);
    const std::vector<Diagnostic>& all = found.all();
    auto first = all.end();  // the error that comes first in the file
    for (auto it = all.begin(); it != all.end(); ++it)
      if (it->severity() == Severity::Error && (first == all.end() || it->span.begin < first->span.begin)) first = it;
    if (first == all.end() || (named_as_scene(src_.file(index).name()) && first->id != DiagId::E0001)) {
      for (const Diagnostic& d : all)
        if (Diagnostic* n = sink_.report(d.id, d.span, d.message)) *n = d;
      return !found.has_errors();
    }
    error(DiagId::E0008, imp, "'" + src_.file(index).name() + "' is not a scene: its first error is " +
                                  diag_info(first->id).code + " (" + diag_info(first->id).summary + ") at " +
                                  src_.location(first->span.begin) +
                                  "; only UTF-8 text named *.sdf has its lines shown");
    return false;
  }

  // The diagnostics of file index's text, at their offsets in the Source;
  // prog's spans too.
  DiagSink read_text(size_t index, ast::Program& prog) const {
    uint32_t base = src_.base(index);
    std::string_view t = src_.file(index).text();
    DiagSink found;
    if (size_t bad = first_invalid_utf8(t); bad != t.size()) {
      auto at = static_cast<uint32_t>(base + bad);
      found.report(DiagId::E0001, {at, at + 1},
                   t[bad] == '\0' ? "a NUL byte: this looks like a binary file, not a scene"
                                  : "invalid UTF-8: the file must be UTF-8 text");
      return found;
    }
    DiagSink local;
    std::vector<Token> tokens = lex(t, local, limits_.lex);
    for (Token& tok : tokens) tok.span = moved(tok.span, base);
    for (const Diagnostic& d : local.all())
      if (Diagnostic* n = found.report(d.id, moved(d.span, base), d.message)) *n = moved(d, base);
    prog = parse(tokens, found, limits_.parse);
    return found;
  }

  static bool named_as_scene(const std::string& name) { return name.size() > 4 && name.ends_with(".sdf"); }

  static Span moved(Span s, uint32_t base) { return {s.begin + base, s.end + base}; }
  static Diagnostic moved(Diagnostic d, uint32_t base) {
    d.span = moved(d.span, base);
    for (Note& n : d.notes) n.span = moved(n.span, base);
    for (FixIt& f : d.fixes) f.span = moved(f.span, base);
    return d;
  }

  Source& src_;
  DiagSink& sink_;
  const ImportOptions& opt_;
  FileLimits limits_;
  std::vector<Frame> chain_;      // the files being loaded, the main one first
  std::set<std::string> loaded_;  // identities of the files loaded
  size_t total_bytes_ = 0;
  int files_ = 0;
};

bool has_imports(const ast::Program& prog) {
  return std::any_of(prog.stmts.begin(), prog.stmts.end(), [](const Stmt& s) { return s.kind == StmtKind::Import; });
}

}  // namespace

void resolve_imports(ast::Program& prog, Source& src, DiagSink& sink, const ImportOptions& options,
                     const FileLimits& limits) {
  if (!has_imports(prog)) return;
  std::optional<std::string> dir;
  if (options.main_has_folder) dir = folder_of(src.name());
  Loader(src, sink, options, limits).resolve(prog, dir);
}

}  // namespace sdf
