// The front end in one call: bytes -> diagnostics and, when clean, a Scene.
//
// Checks the source limits and UTF-8, then lexes and parses, brings in the
// imported files (import.h: through options.imports' reader, as the compiler
// itself does no file I/O) and checks. Keeps the Source (the main file and the
// imported ones) and the syntax tree (imports replaced by what they bring) so
// the driver can render diagnostics and dumps.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "ast.h"
#include "checker.h"
#include "diagnostics.h"
#include "import.h"
#include "lexer.h"
#include "parser.h"

namespace sdf {

struct CompileOptions {
  size_t max_source_bytes = 4u << 20;  // 4 MiB
  LexLimits lex;
  ParseLimits parse;
  CheckLimits check;
  IrLimits ir;
  ImportOptions imports;
};

struct Compilation {
  std::unique_ptr<Source> source;
  DiagSink diags;
  ast::Program program;
  bool parsed = false;  // the syntax tree is complete (no lexical, syntax or import errors)
  std::optional<Scene> scene;
};

Compilation compile(std::string name, std::string text, const CompileOptions& options = {});

}  // namespace sdf
