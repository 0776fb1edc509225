// Imports: a parsed program with import statements -> the same program with
// each import replaced by the definitions of the file it names.
//
// For each `import "PATH"`, in file order, the loader looks for PATH beside
// the importing file (not beside a main text that is no file's), then in each
// search folder in order (an absolute PATH only as it is); reads it through
// the caller's reader (the compiler does no file I/O: the driver passes its
// own, compiler/input.h, which may confine imports to some folders);
// adds it to the Source, so its spans and diagnostics name it; checks it as
// the main input is checked (size limit, UTF-8, NUL bytes); lexes and parses
// it; resolves its own imports; and puts its params, fns, lets and material
// blocks where the import stood. Diagnostics quote an imported file's lines
// only when it is a scene: one that lexes and parses, or that is UTF-8 text
// named *.sdf; any other file's errors are one E0008 at the import, naming
// the file and the place of its first error. Its scene statement and its camera, light, background and render
// blocks are not brought in: an imported file is a library, so any scene file
// can be imported for its definitions.
//
// A file is loaded once however often it is imported (known by its identity,
// not its path, so `a/../lib.sdf` and `lib.sdf` are one file): a later import
// of it brings nothing more. A file that imports one of the files importing it
// is a cycle, E0005 at the import that closes it, its message giving the chain.
// Limits (ImportOptions) bound the number of imported files, the depth of
// imports and their total size, so no input makes the loader read without end.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "ast.h"
#include "diagnostics.h"
#include "lexer.h"
#include "parser.h"

namespace sdf {

// What the reader found at one path.
struct ImportedFile {
  enum class Status {
    Ok,          // text holds the file's first max_bytes + 1 bytes at most
    Missing,     // nothing there: the loader looks in the next place
    NotRegular,  // a folder, a FIFO, a device...: why says which; never opened for reading
    Unreadable,  // there, but it cannot be read: why holds the system's reason
    Outside,     // a confined reader's: the path leads outside its folders (why says so); nothing else is told
  };
  Status status = Status::Missing;
  std::string identity;  // one string for every path to the same file (the driver's: device and inode); empty: the path
  std::string text;
  std::string why;
};

// Looks at path and reads at most max_bytes + 1 bytes of it.
using ImportReader = std::function<ImportedFile(const std::string& path, size_t max_bytes)>;

struct ImportOptions {
  std::vector<std::string> search_dirs;  // -I DIR, in order
  ImportReader reader;                   // empty: an import is an error (E0232)
  std::string main_identity;             // the main file's, so that importing it is a cycle (empty: its name)
  bool main_has_folder = true;           // false: the main text is no file's, so its relative imports are looked for only in search_dirs
  int max_files = 64;                    // imported files, all together
  int max_depth = 16;                    // the main file imports at depth 1
  size_t max_total_bytes = size_t{16} << 20;  // imported files' text, all together
};

// The limits every file read obeys, the main one's too (the defaults are
// CompileOptions').
struct FileLimits {
  size_t max_source_bytes = 4u << 20;
  LexLimits lex = {};
  ParseLimits parse = {};
};

// Replaces every import statement of prog (which has parsed without errors)
// by what it brings; reports into sink. No import statement is left in prog
// afterwards, also after errors. The entry for a fuzzer or a test as well:
// any reader will do (a map of names to texts), and the loader touches no
// file itself.
void resolve_imports(ast::Program& prog, Source& src, DiagSink& sink, const ImportOptions& options,
                     const FileLimits& limits = {});

}  // namespace sdf
