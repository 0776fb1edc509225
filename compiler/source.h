// Source files and spans.
//
// Takes the bytes of a scene file and of the files it imports; gives
// byte-offset spans and, only when a diagnostic is printed, the file, line and
// column of an offset. A source is read as bytes: it is checked for UTF-8
// validity and NUL bytes before lexing. A UTF-8 byte order mark at the very
// start of a file (as some Windows editors write) is not part of its text: it
// is dropped, so spans and columns count from after it.
//
// One Source holds the main file and every file imported into it, in one
// offset space (as clang's SourceManager does): the main file's bytes are the
// offsets [0, n), each imported file follows at a base of its own, one byte
// past the end of the file before, so a Span stays two offsets and still says
// which file it is in. An offset at a file's end (where an "end of file"
// diagnostic points) belongs to that file.
#pragma once
#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

namespace sdf {

// A half-open byte range [begin, end) in one source.
struct Span {
  uint32_t begin = 0;
  uint32_t end = 0;
  static Span cover(Span a, Span b) { return {a.begin < b.begin ? a.begin : b.begin, a.end > b.end ? a.end : b.end}; }
};

struct LineCol {
  uint32_t line = 1;  // 1-based
  uint32_t col = 1;   // 1-based, in characters (code points; a tab is one)
};

// One file's text and its line table. Offsets here are local: 0 is the
// file's first byte (after a byte order mark).
class SourceFile {
 public:
  SourceFile(std::string name, std::string text);

  const std::string& name() const { return name_; }
  std::string_view text() const { return text_; }
  LineCol line_col(uint32_t offset) const;
  // The byte offset where the 1-based line starts.
  uint32_t line_start(uint32_t line) const;
  // The text of the 1-based line, without its newline.
  std::string_view line_text(uint32_t line) const;

 private:
  std::string name_;
  std::string text_;
  std::vector<uint32_t> line_starts_;
  std::vector<uint32_t> continuations_;  // offsets of UTF-8 continuation bytes, for columns
};

// The main file and the files imported into it. name() and text() are the
// main file's, and so are line numbers given to line_start and line_text;
// line_col and location take an offset anywhere, in any file.
class Source {
 public:
  Source(std::string name, std::string text);

  const std::string& name() const { return files_[0].file.name(); }
  std::string_view text() const { return files_[0].file.text(); }
  LineCol line_col(uint32_t offset) const;
  // "FILE:LINE:COL" of an offset, in the file that holds it.
  std::string location(uint32_t offset) const;
  uint32_t line_start(uint32_t line) const { return files_[0].file.line_start(line); }
  std::string_view line_text(uint32_t line) const { return files_[0].file.line_text(line); }

  // Adds an imported file, brought in by the import statement at imported_at
  // (a span in an earlier file); gives its index. Its bytes take the offsets
  // base(index) + i. False (and nothing added) when the offsets would pass
  // 2^32 - 1: the caller's size limits keep far below that.
  bool add_file(std::string name, std::string text, Span imported_at, size_t& index);
  size_t file_count() const { return files_.size(); }
  // File 0 is the main file.
  const SourceFile& file(size_t index) const { return files_[index].file; }
  uint32_t base(size_t index) const { return files_[index].base; }
  // The import statement that brought file index in (not for file 0).
  Span imported_at(size_t index) const { return files_[index].imported_at; }
  // The index of the file holding offset.
  size_t file_index(uint32_t offset) const;
  // The text a span covers, in whichever file holds it (empty for a span
  // that does not lie within one file).
  std::string_view text(Span span) const;
  // Whether offset a comes before offset b in reading order: an imported
  // file's text reads where its import statement stands (as the import brings
  // its definitions there), so "defined before its use" holds across files.
  // Within one file this is a < b.
  bool before(uint32_t a, uint32_t b) const;

 private:
  struct Entry {
    SourceFile file;
    uint32_t base = 0;
    Span imported_at;
  };
  std::deque<Entry> files_;  // a deque: adding a file moves no text, so views into a file's text stay valid
};

// The shortest text that reads back as v ("0.5", "1e-07"); whole numbers
// below 1e15 are written out ("2000000", not "2e+06").
std::string number_text(double v);

// The length in bytes of the character at text[i]: of its UTF-8 sequence when
// that is valid, else 1 (a stray byte counts as one character).
size_t char_length(std::string_view text, size_t i);

// The code point of the character at text[i]; a byte that does not start a
// valid UTF-8 sequence is its own value (so 0x80 to 0xFF).
uint32_t code_point(std::string_view text, size_t i);

// The width of the code point at text[i] in a terminal: 0 for combining marks
// and invisible format characters, 2 for East Asian wide characters and most
// emoji, else 1.
int char_width(std::string_view text, size_t i);

// For a decimal number that std::from_chars finds out of range: true when it
// is too small (it underflows to 0), false when it is too large.
bool underflows(std::string_view number);

// ---- Reading numbers.
//
// Every number sdfc reads from the user (scene literals, flags such as --set,
// --time and --eye, --at and points files) is read by read_number, so all of
// them read alike. The whole text must be one decimal number as
// std::from_chars reads it: an optional sign, digits with an optional '.', an
// optional exponent ("-2", "+.5", "1e-3"); no hexadecimal, no spaces. Then:
// - a non-zero number too small for T reads as the nearest T: a denormal, or
//   a zero of its sign (then underflowed is true). Underflow is rounding, not
//   an error;
// - a number too large for T is BeyondRange, never an infinity;
// - "nan", "inf" and "infinity" (any case, signed) are NotFinite, with value
//   holding them, for the few readers that take them (points, --at);
// - for an integral T the number must be whole ("1.5" and "1e3" are
//   NotANumber).
enum class NumberFault { None, NotANumber, NotFinite, BeyondRange };

template <class T>
struct NumberRead {
  T value = 0;
  NumberFault fault = NumberFault::None;
  bool underflowed = false;
};

// T is float, double, int or long.
template <class T>
NumberRead<T> read_number(std::string_view text);

// What is wrong, naming the text: "'1e400' is beyond the range of a double
// (about 1.8e308)", "'abc' is not a number", "'inf' is not a finite number";
// empty for NumberFault::None.
template <class T>
std::string number_fault_text(std::string_view text, NumberFault fault);

// "'1e-50' underflows a float (the smallest is about 1.4e-45): it reads as 0".
template <class T>
std::string underflow_text(std::string_view text);

// The offset of the first byte that is not part of valid UTF-8 (or is NUL),
// or text.size() when all of it is valid.
size_t first_invalid_utf8(std::string_view text);

}  // namespace sdf
