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

struct CompileOptions {
  // The file name diagnostics give (and imports resolve against, when the
  // text was read from a file).
  std::string name = "<string>";
  // Folders to look for imported files in, after the importing file's own.
  std::vector<std::string> import_dirs = {};
};

struct Compiled {
  std::optional<Scene> scene = {};           // none when some diagnostic is an error
  std::vector<Diagnostic> diagnostics = {};  // errors and warnings, in the order found
  bool ok() const { return scene.has_value(); }
};

// Compiles scene text. Imports are read from the file system (relative to
// options.name's folder, then import_dirs).
SDFC_API Compiled compile(std::string_view text, const CompileOptions& options = {});
// Reads the file at path (one byte past the compiler's source limit at most,
// so an oversized file gets the compiler's error) and compiles it with
// name = path. A file that cannot be read gives one error diagnostic with an
// empty id, the path as file, line 0 and the system's reason.
SDFC_API Compiled compile_file(const std::string& path, const std::vector<std::string>& import_dirs = {});

// "sdfc 0.1.0"'s number.
SDFC_API const char* version();

}  // namespace sdfc
