#include "import.h"

#include <algorithm>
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
  void resolve(ast::Program& prog, const std::string& dir) {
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

  void bring(const Stmt& imp, const std::string& dir, std::vector<Stmt>& out) {
    if (imp.name.empty()) return error(DiagId::E0232, imp, "an empty path: write the file to import, as in 'import \"shapes.sdf\"'");
    if (!opt_.reader) return error(DiagId::E0232, imp, "this compilation reads no files, so it cannot import '" + imp.name + "'");
    Found f;
    if (!find(imp, dir, f) || !admitted(imp, f)) return;
    size_t index = 0;
    if (!src_.add_file(f.path, std::move(f.file.text), imp.name_span, index))
      return error(DiagId::E0006, imp, "the imported files are too large all together");
    ast::Program prog;
    if (!parse_file(index, prog)) return;
    chain_.push_back({f.identity, f.path});
    resolve(prog, folder_of(f.path));
    chain_.pop_back();
    for (Stmt& s : prog.stmts)
      if (brought(s)) out.push_back(std::move(s));
  }

  // The places looked at, in order: beside the importing file, then each
  // search folder; an absolute path only as it is.
  std::vector<std::string> places(const std::string& path, const std::string& dir) const {
    if (path.front() == '/') return {path};
    std::vector<std::string> out{joined(dir, path)};
    for (const std::string& d : opt_.search_dirs) out.push_back(joined(d, path));
    return out;
  }

  bool find(const Stmt& imp, const std::string& dir, Found& f) {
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
      }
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

  // Checks, lexes and parses file index; its spans move to the file's base.
  bool parse_file(size_t index, ast::Program& prog) {
    const SourceFile& file = src_.file(index);
    uint32_t base = src_.base(index);
    std::string_view t = file.text();
    if (size_t bad = first_invalid_utf8(t); bad != t.size()) {
      auto at = static_cast<uint32_t>(base + bad);
      sink_.report(DiagId::E0001, {at, at + 1},
                   t[bad] == '\0' ? "a NUL byte: this looks like a binary file, not a scene"
                                  : "invalid UTF-8: the file must be UTF-8 text");
      return false;
    }
    DiagSink local;
    std::vector<Token> tokens = lex(t, local, limits_.lex);
    for (Token& tok : tokens) tok.span = moved(tok.span, base);
    for (const Diagnostic& d : local.all()) {
      Diagnostic* n = sink_.report(d.id, moved(d.span, base), d.message);
      if (!n) continue;
      for (Note note : d.notes) n->notes.push_back({moved(note.span, base), note.message, note.has_span});
    }
    bool lexed = !local.has_errors();
    int before = sink_.error_count();
    prog = parse(tokens, sink_, limits_.parse);
    return lexed && sink_.error_count() == before;
  }

  static Span moved(Span s, uint32_t base) { return {s.begin + base, s.end + base}; }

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
  Loader(src, sink, options, limits).resolve(prog, folder_of(src.name()));
}

}  // namespace sdf
