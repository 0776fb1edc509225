// Fuzz target: the front end. Any bytes go through the lexer, the parser and
// the checker; every diagnostic is rendered and every dump written. A crash,
// a hang, a sanitizer report or an uncaught exception is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "compile.h"
#include "tape.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  sdf::Compilation c = sdf::compile("fuzz.sdf", text);
  for (const sdf::Diagnostic& d : c.diags.all()) (void)sdf::render(*c.source, d, false);
  if (c.parsed) (void)sdf::ast::dump(c.program, *c.source);
  if (c.scene) {
    (void)sdf::dump_ir(c.scene->ir, c.scene->distance(), c.scene->param_names());
    (void)sdf::dump_tape(sdf::make_tape(c.scene->ir, c.scene->distance()), c.scene->param_names());
  }
  return 0;
}
