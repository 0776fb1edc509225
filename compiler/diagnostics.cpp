#include "diagnostics.h"

#include <algorithm>
#include <cstdio>

namespace sdf {

static const DiagInfo kInfos[] = {
#define DIAG(id, sev, slug, summary) {#id, Severity::sev, slug, summary},
#include "diagnostics.def"
#undef DIAG
};

const DiagInfo& diag_info(DiagId id) { return kInfos[static_cast<int>(id)]; }

std::vector<DiagId> all_diag_ids() {
  std::vector<DiagId> ids;
  for (size_t i = 0; i < std::size(kInfos); ++i) ids.push_back(static_cast<DiagId>(i));
  return ids;
}

Diagnostic* DiagSink::report(DiagId id, Span span, std::string message) {
  if (stopped_ || !seen_.insert({id, span.begin, span.end}).second) return nullptr;
  bool error = diag_info(id).severity == Severity::Error;
  if (error && errors_ >= max_errors) {
    stopped_ = true;
    diags_.push_back({.id = DiagId::E0204, .span = span,
                      .message = "too many errors (" + std::to_string(max_errors) + "); stopping here"});
    ++errors_;
    return nullptr;
  }
  if (!error && warnings_ >= max_warnings) {
    ++dropped_warnings_;
    return nullptr;
  }
  ++(error ? errors_ : warnings_);
  diags_.push_back({.id = id, .span = span, .message = std::move(message)});
  return &diags_.back();
}

// FILE:LINE:COL, the file name as a terminal may show it.
static std::string location(const Source& src, uint32_t offset) { return terminal_text(src.location(offset)); }

// How one character of a source line is shown: '?' for a control character
// or a byte that is not valid UTF-8, anything else (a tab too) as itself.
static std::string_view shown(std::string_view line, size_t i, size_t n) {
  auto u = static_cast<unsigned char>(line[i]);
  if (n == 1 && ((u < 0x20 && u != '\t') || u == 0x7F || u >= 0x80)) return "?";
  return line.substr(i, n);
}

// The characters of a long line that are shown: a window that starts a
// little before the span, so that one line of a 4 MiB file is not printed
// whole for each of its diagnostics.
struct Window {
  size_t first = 0, last = 0;  // character indices, [first, last)
  bool cut_before() const { return first > 0; }
};
static Window window(std::string_view line, size_t begin) {
  constexpr size_t max_shown = 120, before = 40;
  size_t chars = 0, begin_char = 0;
  for (size_t i = 0; i < line.size(); i += char_length(line, i), ++chars)
    if (i < begin) begin_char = chars + 1;
  if (chars <= max_shown) return {0, chars};
  size_t first = begin_char > before ? begin_char - before : 0;
  return {first, std::min(chars, first + max_shown - 20)};
}

// The source line with a caret underline. The padding copies the line's tabs
// and gives each character the width a terminal shows it with, so the carets
// stand under the span after any non-ASCII text. The line is the one of the
// file holding the span (an imported file's, for a span in it).
static void render_excerpt(const Source& all, Span global, bool colour, std::string& out) {
  size_t file = all.file_index(global.begin);
  const SourceFile& src = all.file(file);
  Span span{global.begin - all.base(file), global.end - all.base(file)};
  if (src.text().empty()) return;  // E0002 keeps no text: nothing to show
  LineCol lc = src.line_col(span.begin);
  std::string_view line = src.line_text(lc.line);
  size_t begin = span.begin - src.line_start(lc.line);
  size_t end = span.end - src.line_start(lc.line);
  Window w = window(line, begin);
  std::string text = w.cut_before() ? "..." : "", pad = w.cut_before() ? "   " : "";
  size_t carets = 0, c = 0, i = 0;
  for (; i < line.size() && c < w.last; i += char_length(line, i), ++c) {
    if (c < w.first) continue;
    text += shown(line, i, char_length(line, i));
    size_t width = line[i] == '\t' ? 1 : static_cast<size_t>(char_width(line, i));
    if (i < begin) pad += line[i] == '\t' ? "\t" : std::string(width, ' ');
    else if (i < end) carets += width;
  }
  if (i < line.size()) text += "...";
  std::string num = std::to_string(lc.line);
  out += " " + num + " | " + text + "\n";
  out += " " + std::string(num.size(), ' ') + " | " + pad;
  if (colour) out += "\x1b[1;32m";
  out += std::string(std::max<size_t>(carets, 1), '^');
  if (colour) out += "\x1b[0m";
  out += "\n";
}

std::string apply_fixes(std::string_view text, const Diagnostic& d) {
  std::vector<FixIt> fixes = d.fixes;
  std::sort(fixes.begin(), fixes.end(), [](const FixIt& a, const FixIt& b) { return a.span.begin > b.span.begin; });
  std::string out(text);
  for (const FixIt& f : fixes)
    if (f.span.begin <= f.span.end && f.span.end <= out.size()) out.replace(f.span.begin, f.span.end - f.span.begin, f.text);
  return out;
}

// One source line as the fix-its on it leave it, with '~' under each new
// text; a line that only loses text is shown as it is, '-' under the loss.
// Lines longer than a screen are left out (the help line says what to do).
static void render_fixed_line(const Source& src, uint32_t line, const std::vector<const FixIt*>& fixes, bool colour,
                              std::string& out) {
  constexpr size_t max_shown = 160;
  std::string_view text = src.line_text(line);
  uint32_t start = src.line_start(line);
  if (text.size() > max_shown) return;
  bool only_deletes = true;
  for (const FixIt* f : fixes) only_deletes = only_deletes && f->text.empty();
  std::string shown_text, marks;
  auto keep = [&](std::string_view piece, char mark) {
    for (size_t i = 0; i < piece.size(); i += char_length(piece, i)) {
      shown_text += shown(piece, i, char_length(piece, i));
      size_t width = piece[i] == '\t' ? 1 : static_cast<size_t>(char_width(piece, i));
      marks += mark == ' ' && piece[i] == '\t' ? std::string("\t") : std::string(width, mark);
    }
  };
  size_t at = 0;
  for (const FixIt* f : fixes) {
    size_t b = f->span.begin - start, e = std::min<size_t>(f->span.end - start, text.size());
    keep(text.substr(at, b - at), ' ');
    if (only_deletes) keep(text.substr(b, e - b), '-');
    else keep(f->text, '~');
    at = e;
  }
  keep(text.substr(at), ' ');
  while (!marks.empty() && (marks.back() == ' ' || marks.back() == '\t')) marks.pop_back();
  std::string num = std::to_string(line);
  out += " " + num + " | " + shown_text + "\n";
  out += " " + std::string(num.size(), ' ') + " | ";
  if (colour) out += "\x1b[1;36m";
  out += marks;
  if (colour) out += "\x1b[0m";
  out += "\n";
}

// "  help: ...", then each line that the fix-its change.
static void render_help(const Source& src, const Diagnostic& d, bool colour, std::string& out) {
  if (d.help.empty()) return;
  out += colour ? "  \x1b[1;36mhelp\x1b[0m: " : "  help: ";
  out += terminal_text(d.help) + "\n";
  if (src.text().empty()) return;
  std::vector<const FixIt*> fixes;
  for (const FixIt& f : d.fixes)
    if (f.span.begin <= f.span.end && f.span.end <= src.text().size()) fixes.push_back(&f);
  std::sort(fixes.begin(), fixes.end(), [](const FixIt* a, const FixIt* b) { return a->span.begin < b->span.begin; });
  for (size_t i = 0; i < fixes.size();) {
    uint32_t line = src.line_col(fixes[i]->span.begin).line;
    std::vector<const FixIt*> on_line;
    for (; i < fixes.size() && src.line_col(fixes[i]->span.begin).line == line; ++i)
      if (src.line_col(fixes[i]->span.end).line == line) on_line.push_back(fixes[i]);
    if (!on_line.empty()) render_fixed_line(src, line, on_line, colour, out);
  }
}

// For a diagnostic in an imported file, the chain of imports that brought
// the file in, nearest first (as a C compiler's "In file included from").
static void import_chain(const Source& src, uint32_t offset, std::string& out) {
  for (size_t file = src.file_index(offset); file != 0;) {
    Span at = src.imported_at(file);
    out += "  note: " + terminal_text(src.file(file).name()) + " is imported at " + location(src, at.begin) + "\n";
    file = src.file_index(at.begin);
  }
}

std::string render_diagnostic(const Source& src, const Diagnostic& d, bool colour) {
  const DiagInfo& info = diag_info(d.id);
  const char* sev = info.severity == Severity::Error ? "error" : info.severity == Severity::Warning ? "warning" : "note";
  const char* col = info.severity == Severity::Error ? "\x1b[1;31m" : "\x1b[1;35m";
  std::string out = location(src, d.span.begin) + ": ";
  if (colour) out += col;
  out += std::string(sev) + "[" + info.code + "]";
  if (colour) out += "\x1b[0m\x1b[1m";
  out += ": " + terminal_text(d.message);
  if (colour) out += "\x1b[0m";
  out += "\n";
  render_excerpt(src, d.span, colour, out);
  import_chain(src, d.span.begin, out);
  for (const Note& n : d.notes) {
    if (n.has_span) {
      out += location(src, n.span.begin) + ": note: " + terminal_text(n.message) + "\n";
      render_excerpt(src, n.span, colour, out);
    } else {
      out += "  note: " + terminal_text(n.message) + "\n";
    }
  }
  render_help(src, d, colour, out);
  return out;
}

std::string render_all(const Source& src, const DiagSink& sink, bool colour) {
  std::string out;
  for (const Diagnostic& d : sink.all()) out += render_diagnostic(src, d, colour);
  if (int n = sink.dropped_warnings(); n > 0)
    out += "... and " + std::to_string(n) + " more warning" + (n == 1 ? "" : "s") + "\n";
  return out;
}

// "file":...,"line":...,...,"end_offset":... of a span, in the file holding it.
static std::string json_location(const Source& all, Span global) {
  size_t file = all.file_index(global.begin);
  const SourceFile& src = all.file(file);
  uint32_t begin = global.begin - all.base(file), end = std::max(global.end, global.begin) - all.base(file);
  LineCol a = src.line_col(begin), b = src.line_col(end);
  return "\"file\":" + json_string(src.name()) + ",\"line\":" + std::to_string(a.line) +
         ",\"column\":" + std::to_string(a.col) + ",\"end_line\":" + std::to_string(b.line) +
         ",\"end_column\":" + std::to_string(b.col) + ",\"offset\":" + std::to_string(begin) +
         ",\"end_offset\":" + std::to_string(end);
}

static std::string json_notes(const Source& src, const Diagnostic& d) {
  std::vector<std::string> notes;
  for (size_t file = src.file_index(d.span.begin); file != 0;) {
    Span at = src.imported_at(file);
    notes.push_back("{\"message\":" + json_string(src.file(file).name() + " is imported here") + "," +
                    json_location(src, at) + "}");
    file = src.file_index(at.begin);
  }
  for (const Note& n : d.notes)
    notes.push_back("{\"message\":" + json_string(n.message) + (n.has_span ? "," + json_location(src, n.span) : "") + "}");
  std::string out = "[";
  for (const std::string& n : notes) out += (out.size() > 1 ? "," : "") + n;
  return out + "]";
}

std::string render_diagnostic_json(const Source& src, const Diagnostic& d) {
  const DiagInfo& info = diag_info(d.id);
  const char* sev = info.severity == Severity::Error ? "error" : info.severity == Severity::Warning ? "warning" : "note";
  std::string out = std::string("{\"severity\":\"") + sev + "\",\"id\":\"" + info.code + "\",\"slug\":" +
                    json_string(info.slug) + ",\"message\":" + json_string(d.message) + "," + json_location(src, d.span) +
                    ",\"notes\":" + json_notes(src, d) + ",\"help\":" + (d.help.empty() ? "null" : json_string(d.help)) +
                    ",\"fixes\":[";
  for (size_t i = 0; i < d.fixes.size(); ++i)
    out += (i ? ",{" : "{") + json_location(src, d.fixes[i].span) + ",\"text\":" + json_string(d.fixes[i].text) + "}";
  return out + "]}\n";
}

std::string render_all_json(const Source& src, const DiagSink& sink) {
  std::string out;
  for (const Diagnostic& d : sink.all()) out += render_diagnostic_json(src, d);
  return out;
}

// Optimal string alignment distance: insertions, deletions, substitutions
// and transpositions of neighbours ("fvo" for "fov") each cost 1, the
// typist's commonest slips.
static size_t edit_distance(std::string_view a, std::string_view b) {
  size_t w = b.size() + 1;
  std::vector<size_t> d((a.size() + 1) * w);
  for (size_t j = 0; j < w; ++j) d[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    d[i * w] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t& x = d[i * w + j];
      x = std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1, d[(i - 1) * w + j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) x = std::min(x, d[(i - 2) * w + j - 2] + 1);
    }
  }
  return d[a.size() * w + b.size()];
}

std::string_view closest_name(std::string_view name, const std::vector<std::string_view>& candidates) {
  std::string_view best;
  size_t best_d = 0;
  size_t limit = std::max<size_t>(1, name.size() / 3);
  for (std::string_view c : candidates) {
    if (c == name) continue;
    size_t d = edit_distance(name, c);
    if (d > limit || d >= std::max(name.size(), c.size())) continue;  // nothing in common
    if (best.empty() || d < best_d || (d == best_d && c < best)) { best = c; best_d = d; }
  }
  return best;
}

}  // namespace sdf
