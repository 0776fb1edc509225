// libsdfc, compiling: scene text -> a Scene and its diagnostics as data.
//
// Errors are values throughout libsdfc: no function of it throws for bad
// input (a scene with errors, an unknown param, a target or backend this
// build lacks, no GL context). A Compiled without a scene holds at least one
// error diagnostic; the other calls return a Status, or a struct with an
// `error` string that is empty on success. Only running out of memory
// (std::bad_alloc) escapes, as from the standard library.
//
// The headers under include/sdfc/ include only the standard library and
// need C++17.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sdfc/export.h"

namespace sdfc {

enum class Severity { Error, Warning, Note };

// One diagnostic of the compiler, as `sdfc check` prints it.
struct Diagnostic {
  Severity severity = Severity::Error;
  std::string id = {};       // "E0301": a row of the compiler's diagnostics table
  std::string message = {};  // "unknown primitive 'spehre' (did you mean 'sphere'?)"
  std::string file = {};     // the name given to compile(), or an imported file's path
  int line = 0;         // 1-based
  int column = 0;       // 1-based, in characters
  // The whole text: "FILE:LINE:COL: error[ID]: MESSAGE", the source line with
  // a caret underline, notes and help lines (no colour).
  std::string rendered = {};
};

// A Scene's param: its default and range (compile-time constants).
struct Param {
  std::string name = {};
  double value = 0;  // the default
  double lo = 0, hi = 0;
};

// The result of a call that returns nothing else: error is empty on success.
struct Status {
  std::string error = {};
  bool ok() const { return error.empty(); }
};

// The time and the params of one evaluation or frame: each param not named
// keeps its default. A name the scene does not declare, or a value outside
// the param's range, is an error of the call that takes the Frame.
struct Frame {
  double time = 0;
  std::vector<std::pair<std::string, double>> params = {};
};

// A checked scene. Copies share one immutable compilation (cheap to copy;
// safe to use from several threads at once).
class SDFC_API Scene {
 public:
  const std::vector<Param>& params() const;
  const std::string& name() const;  // CompileOptions::name, or compile_file's path

  // libsdfc's own: a Scene is made by compile() (Impl is not in the headers).
  struct Impl;
  explicit Scene(std::shared_ptr<const Impl> impl);
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

// Which files an `import` in a scene may read. A host compiling scenes it
// does not trust keeps the default, Confined, or takes None.
enum class Imports {
  // Only files inside import_dirs, and for compile_file inside the scene
  // file's folder, compared with every symbolic link resolved: `../`, an
  // absolute path elsewhere or a link pointing outside is error E0007 at the
  // import, and no file outside those folders is opened.
  Confined,
  // No file at all: every import is error E0232.
  None,
  // Any path the process can read, links followed: the sdfc command's rule.
  Anywhere,
};

struct CompileOptions {
  // The file name diagnostics give. compile() reads no file by it: the
  // relative imports of the text are looked for only in import_dirs.
  std::string name = "<string>";
  // Folders to look for imported files in, in order, after the importing
  // file's own (an imported file's, or compile_file's scene's). A folder
  // holding a NUL byte is an error of the call.
  std::vector<std::string> import_dirs = {};
  Imports imports = Imports::Confined;
};

struct Compiled {
  std::optional<Scene> scene = {};           // none when some diagnostic is an error
  std::vector<Diagnostic> diagnostics = {};  // errors and warnings, in the order found
  bool ok() const { return scene.has_value(); }
};

// Compiles scene text. Imports are read from the file system as
// options.imports allows, a relative one only from import_dirs. An imported
// file's lines are quoted in diagnostics only when it is a scene (it parses,
// or it is UTF-8 text named *.sdf); any other is error E0008 naming the file
// and its first error's line and column.
SDFC_API Compiled compile(std::string_view text, const CompileOptions& options = {});
// Reads the file at path (one byte past the compiler's source limit at most,
// so an oversized file gets the compiler's error) and compiles it with
// name = path, its relative imports looked for beside it first. A file that
// cannot be read, or a path holding a NUL byte, gives one error diagnostic
// with an empty id, the path as file, line 0 and the reason.
SDFC_API Compiled compile_file(const std::string& path, const std::vector<std::string>& import_dirs = {},
                               Imports imports = Imports::Confined);

// "sdfc 0.1.0"'s number.
SDFC_API const char* version();

}  // namespace sdfc
