// Diagnostics as data.
//
// Stages push diagnostics into a DiagSink and never print or exit; the driver
// renders them. Every diagnostic has an id from diagnostics.def, a severity, a
// primary span and a message, and may carry notes with spans of their own,
// a help line (what to write instead) and fix-its: replacements that are
// certain, each a span of the source and the text to put there.
#pragma once
#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "escape.h"
#include "source.h"

namespace sdf {

enum class Severity { Error, Warning, Note };

enum class DiagId {
#define DIAG(id, sev, slug, summary) id,
#include "diagnostics.def"
#undef DIAG
};

struct DiagInfo {
  const char* code;  // "E0301"
  Severity severity;
  const char* slug;
  const char* summary;
};
const DiagInfo& diag_info(DiagId id);
// All ids in table order (for docs and tests).
std::vector<DiagId> all_diag_ids();

struct Note {
  Span span;
  std::string message;
  bool has_span = true;
};

// Put `text` where `span` is (an empty text deletes the span, an empty span
// inserts). Fix-its of one diagnostic do not overlap.
struct FixIt {
  Span span;
  std::string text;
};

struct Diagnostic {
  DiagId id;
  Span span;
  std::string message;
  std::vector<Note> notes = {};
  std::string help = {};          // "write 'k: 0.2'"; empty: none
  std::vector<FixIt> fixes = {};  // the replacements the help describes, when certain
  Severity severity() const { return diag_info(id).severity; }
};

class DiagSink {
 public:
  static constexpr int max_errors = 50;
  static constexpr int max_warnings = 50;

  // Reports a diagnostic and gives it for notes to be added, or nullptr when
  // it is not kept. The same id at the same span is reported once; past
  // max_errors errors the sink records one E0204 and drops the rest; past
  // max_warnings warnings it only counts the rest (dropped_warnings).
  Diagnostic* report(DiagId id, Span span, std::string message);
  bool has_errors() const { return errors_ > 0; }
  int error_count() const { return errors_; }
  int dropped_warnings() const { return dropped_warnings_; }
  bool stopped() const { return stopped_; }
  const std::vector<Diagnostic>& all() const { return diags_; }

 private:
  std::vector<Diagnostic> diags_;
  std::set<std::tuple<DiagId, uint32_t, uint32_t>> seen_;  // (id, begin, end) of each report
  int errors_ = 0;
  int warnings_ = 0;
  int dropped_warnings_ = 0;
  bool stopped_ = false;
};

// Renders one diagnostic like a compiler: FILE:LINE:COL: error[ID]: MESSAGE,
// then the source line and a caret underline, its notes, and its help line
// ("  help: ...") followed by each line its fix-its change, as it reads once
// they are applied, with '~' under the new text ('-' under deleted text
// where a line only loses text). Colour only when asked.
// The column is in characters; the caret line copies the source line's tabs
// and allows for characters that a terminal shows zero or two columns wide.
std::string render_diagnostic(const Source& src, const Diagnostic& d, bool colour);
// Renders every diagnostic of the sink, then "... and N more warnings" when
// some were dropped.
std::string render_all(const Source& src, const DiagSink& sink, bool colour);
// Renders one diagnostic as one line of JSON, for editors and CI (`sdfc check
// --format json`), ending in a newline:
//   {"severity":"error","id":"E0201","slug":"...","message":"...",
//    "file":"scene.sdf","line":3,"column":7,"end_line":3,"end_column":13,
//    "offset":40,"end_offset":46,"notes":[...],"help":"..." or null,
//    "fixes":[{"file":...,"line":...,...,"text":"..."}]}
// Lines and columns are 1-based and counted as in the text rendering
// (columns in characters: UTF-8 code points, a tab one); the end is
// exclusive (the character after the span). offset and end_offset are byte
// offsets in the named file. Each note has "message" and, when it has a
// span, the same location fields; a diagnostic in an imported file first
// gets one note per import that brought the file in ("FILE is imported
// here"), nearest first, as the text rendering does. Strings are escape.h's
// json_string: non-ASCII text stays UTF-8, a byte that is not UTF-8 becomes
// U+FFFD.
std::string render_diagnostic_json(const Source& src, const Diagnostic& d);
// Every diagnostic of the sink, one line each (dropped warnings are not
// listed: DiagSink::dropped_warnings says how many).
std::string render_all_json(const Source& src, const DiagSink& sink);

// The source with the diagnostic's fix-its applied (for tests and tools).
std::string apply_fixes(std::string_view text, const Diagnostic& d);

// "did you mean" support: the closest candidate within a small edit distance,
// or an empty view.
std::string_view closest_name(std::string_view name, const std::vector<std::string_view>& candidates);

}  // namespace sdf
