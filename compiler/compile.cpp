#include "compile.h"

namespace sdf {

Compilation compile(std::string name, std::string text, const CompileOptions& options) {
  Compilation c;
  if (text.size() > options.max_source_bytes) {
    // the driver stops reading one byte past the limit, so the true size is
    // not known here: only that it is over
    std::string msg = "the input is longer than " + std::to_string(options.max_source_bytes) +
                      " bytes; the source size limit is " + std::to_string(options.max_source_bytes) + " bytes";
    text.clear();
    c.source = std::make_unique<Source>(std::move(name), std::move(text));
    c.diags.report(DiagId::E0002, {0, 0}, msg);
    return c;
  }
  c.source = std::make_unique<Source>(std::move(name), std::move(text));
  std::string_view t = c.source->text();
  size_t bad = first_invalid_utf8(t);
  if (bad != t.size()) {
    auto at = static_cast<uint32_t>(bad);
    c.diags.report(DiagId::E0001, {at, at + 1},
                   t[bad] == '\0' ? "a NUL byte: this looks like a binary file, not a scene"
                                  : "invalid UTF-8: the file must be UTF-8 text");
    return c;
  }
  std::vector<Token> tokens = lex(*c.source, c.diags, options.lex);
  c.program = parse(tokens, c.diags, options.parse);
  if (!c.diags.has_errors())
    resolve_imports(c.program, *c.source, c.diags, options.imports,
                    {.max_source_bytes = options.max_source_bytes, .lex = options.lex, .parse = options.parse});
  c.parsed = !c.diags.has_errors();
  if (!c.parsed) return c;
  c.scene = check(c.program, *c.source, c.diags, options.check, options.ir);
  return c;
}

}  // namespace sdf
