#include "diagnostics.h"

#include <algorithm>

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
  if (stopped_) return nullptr;
  for (auto& d : diags_)
    if (d.id == id && d.span.begin == span.begin && d.span.end == span.end) return nullptr;
  bool error = diag_info(id).severity == Severity::Error;
  if (error && errors_ >= max_errors) {
    stopped_ = true;
    diags_.push_back({DiagId::E0204, span, "too many errors (" + std::to_string(max_errors) + "); stopping here", {}});
    ++errors_;
    return nullptr;
  }
  if (error) ++errors_;
  diags_.push_back({id, span, std::move(message), {}});
  return &diags_.back();
}

static std::string location(const Source& src, uint32_t offset) {
  LineCol lc = src.line_col(offset);
  return src.name() + ":" + std::to_string(lc.line) + ":" + std::to_string(lc.col);
}

// Bytes that are not printable text (control characters, and every non-ASCII
// byte of a line that is not valid UTF-8) are shown as '?'.
static std::string printable(std::string_view line) {
  bool utf8 = first_invalid_utf8(line) == line.size();
  std::string out(line);
  for (char& c : out) {
    auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t') || u == 0x7F || (u >= 0x80 && !utf8)) c = '?';
  }
  return out;
}

// The source line with a caret underline. The prefix keeps the line's tabs and
// counts UTF-8 characters, not bytes, so the carets line up in a terminal.
static void render_excerpt(const Source& src, Span span, bool colour, std::string& out) {
  LineCol lc = src.line_col(span.begin);
  std::string line = printable(src.line_text(lc.line));
  std::string num = std::to_string(lc.line);
  std::string pad(num.size(), ' ');
  out += " " + num + " | " + line + "\n";
  out += " " + pad + " | ";
  size_t start = lc.col - 1;
  for (size_t i = 0; i < start && i < line.size(); ++i) {
    auto u = static_cast<unsigned char>(line[i]);
    if ((u & 0xC0) == 0x80) continue;  // a UTF-8 continuation byte
    out += line[i] == '\t' ? '\t' : ' ';
  }
  size_t len = span.end > span.begin ? span.end - span.begin : 1;
  if (start + len > line.size()) len = line.size() > start ? line.size() - start : 1;
  if (colour) out += "\x1b[1;32m";
  out += std::string(len, '^');
  if (colour) out += "\x1b[0m";
  out += "\n";
}

std::string render(const Source& src, const Diagnostic& d, bool colour) {
  const DiagInfo& info = diag_info(d.id);
  const char* sev = info.severity == Severity::Error ? "error" : info.severity == Severity::Warning ? "warning" : "note";
  const char* col = info.severity == Severity::Error ? "\x1b[1;31m" : "\x1b[1;35m";
  std::string out = location(src, d.span.begin) + ": ";
  if (colour) out += col;
  out += std::string(sev) + "[" + info.code + "]";
  if (colour) out += "\x1b[0m\x1b[1m";
  out += ": " + d.message;
  if (colour) out += "\x1b[0m";
  out += "\n";
  render_excerpt(src, d.span, colour, out);
  for (const Note& n : d.notes) {
    if (n.has_span) {
      out += location(src, n.span.begin) + ": note: " + n.message + "\n";
      render_excerpt(src, n.span, colour, out);
    } else {
      out += "  note: " + n.message + "\n";
    }
  }
  return out;
}

static size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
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
