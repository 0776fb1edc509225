#include "compile.h"

namespace sdf {

// The errors are only C's '&&' and '||', which the lexer reads as 'and' and
// 'or': whether 'and' or intersect(a, b) is the fix depends on the
// operands' types, so the scene is checked on a sink of its own, where
// Checker::c_operator reports each with its help and fix-it, and those are
// taken into the lexer's E0101; the scene itself stays unchecked. A scene
// with imports is left as it is (they are not resolved after an error).
static void fix_c_operators(Compilation& c, const CompileOptions& options) {
  for (const ast::Stmt& s : c.program.stmts)  // first: an import's errors have spans in its own file
    if (s.kind == ast::StmtKind::Import) return;
  std::string_view t = c.source->text();
  for (const Diagnostic& d : c.diags.all())
    if (d.severity() == Severity::Error &&
        (d.id != DiagId::E0101 || d.span.begin >= t.size() || (t[d.span.begin] != '&' && t[d.span.begin] != '|')))
      return;
  if (c.diags.dropped_warnings() > 0) return;
  DiagSink found, out;
  check(c.program, *c.source, found, options.check, options.ir);
  for (const Diagnostic& d : c.diags.all()) {
    Diagnostic* r = out.report(d.id, d.span, d.message);
    if (!r) continue;
    *r = d;
    for (const Diagnostic& f : found.all())
      if (f.id == DiagId::E0101 && f.span.begin == d.span.begin && f.span.end == d.span.end) {
        r->help = f.help;
        r->fixes = f.fixes;
      }
  }
  c.diags = std::move(out);
}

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
  if (!c.parsed) {
    fix_c_operators(c, options);
    return c;
  }
  c.scene = check(c.program, *c.source, c.diags, options.check, options.ir);
  return c;
}

}  // namespace sdf
