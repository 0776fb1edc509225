#include "source.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <type_traits>

namespace sdf {

static bool is_continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

SourceFile::SourceFile(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {
  if (text_.starts_with("\xEF\xBB\xBF")) text_.erase(0, 3);
  line_starts_.push_back(0);
  for (size_t i = 0; i < text_.size(); ++i) {
    if (text_[i] == '\n') line_starts_.push_back(static_cast<uint32_t>(i + 1));
    if (is_continuation(text_[i])) continuations_.push_back(static_cast<uint32_t>(i));
  }
}

// A column counts the bytes since the line's start, less the UTF-8
// continuation bytes among them: every character before the offset is valid
// UTF-8 (the first invalid byte stops the compilation, and is counted itself).
LineCol SourceFile::line_col(uint32_t offset) const {
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  auto line = static_cast<uint32_t>(it - line_starts_.begin());
  uint32_t start = line_starts_[line - 1];
  auto from = std::lower_bound(continuations_.begin(), continuations_.end(), start);
  auto to = std::lower_bound(from, continuations_.end(), offset);
  return {line, offset - start - static_cast<uint32_t>(to - from) + 1};
}

uint32_t SourceFile::line_start(uint32_t line) const {
  if (line == 0 || line > line_starts_.size()) return static_cast<uint32_t>(text_.size());
  return line_starts_[line - 1];
}

std::string_view SourceFile::line_text(uint32_t line) const {
  if (line == 0 || line > line_starts_.size()) return {};
  size_t begin = line_starts_[line - 1];
  size_t end = line < line_starts_.size() ? line_starts_[line] - 1 : text_.size();
  std::string_view s(text_);
  s = s.substr(begin, end - begin);
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
  return s;
}

Source::Source(std::string name, std::string text) {
  files_.push_back({.file = SourceFile(std::move(name), std::move(text)), .base = 0, .imported_at = {}});
}

bool Source::add_file(std::string name, std::string text, Span imported_at, size_t& index) {
  const Entry& last = files_.back();
  uint64_t base = uint64_t{last.base} + last.file.text().size() + 1;
  SourceFile file(std::move(name), std::move(text));
  if (base + file.text().size() + 1 > UINT32_MAX) return false;
  index = files_.size();
  files_.push_back({.file = std::move(file), .base = static_cast<uint32_t>(base), .imported_at = imported_at});
  return true;
}

size_t Source::file_index(uint32_t offset) const {
  auto it = std::upper_bound(files_.begin(), files_.end(), offset,
                             [](uint32_t o, const Entry& e) { return o < e.base; });
  return static_cast<size_t>(it - files_.begin()) - 1;
}

std::string_view Source::text(Span span) const {
  const Entry& e = files_[file_index(span.begin)];
  std::string_view t = e.file.text();
  if (span.end < span.begin || span.end - e.base > t.size()) return {};
  return t.substr(span.begin - e.base, span.end - span.begin);
}

// The offsets from the main file down to offset: each import statement on
// the way, then offset itself.
static std::vector<uint32_t> reading_path(const Source& src, uint32_t offset) {
  std::vector<uint32_t> path{offset};
  for (size_t f = src.file_index(offset); f != 0; f = src.file_index(path.back())) path.push_back(src.imported_at(f).begin);
  return {path.rbegin(), path.rend()};
}

bool Source::before(uint32_t a, uint32_t b) const {
  if (files_.size() == 1) return a < b;
  return reading_path(*this, a) < reading_path(*this, b);
}

LineCol Source::line_col(uint32_t offset) const {
  size_t i = file_index(offset);
  return files_[i].file.line_col(offset - files_[i].base);
}

std::string Source::location(uint32_t offset) const {
  LineCol lc = line_col(offset);
  return file(file_index(offset)).name() + ":" + std::to_string(lc.line) + ":" + std::to_string(lc.col);
}

std::string number_text(double v) {
  char buf[32];
  auto fmt = std::fabs(v) < 1e15 && v == std::floor(v) ? std::chars_format::fixed : std::chars_format::general;
  auto r = std::to_chars(buf, buf + sizeof buf, v, fmt);
  return std::string(buf, r.ptr);
}

// strtod, unlike from_chars, gives a value on ERANGE: about 0 for an
// underflow, HUGE_VAL for an overflow. sdfc never sets a locale, so '.' is
// the decimal point.
bool underflows(std::string_view number) {
  std::string s(number);
  double v = std::strtod(s.c_str(), nullptr);
  return std::fabs(v) < 1;
}

namespace {

// How the messages name each type and its range.
template <class T>
struct Numeric;
template <>
struct Numeric<float> {
  static constexpr const char* name = "a float";
  static constexpr const char* range = "(about 3.4e38)";
  static constexpr const char* smallest = "about 1.4e-45";
};
template <>
struct Numeric<double> {
  static constexpr const char* name = "a double";
  static constexpr const char* range = "(about 1.8e308)";
  static constexpr const char* smallest = "about 4.9e-324";
};
template <>
struct Numeric<int> {
  static constexpr const char* name = "an int";
  static constexpr const char* range = "(-2147483648 to 2147483647)";
};
template <>
struct Numeric<long> {
  static constexpr const char* name = "a long";
  static constexpr const char* range = "(-9223372036854775808 to 9223372036854775807)";
};

}  // namespace

// from_chars leaves the value alone on an error, so a fault reads as 0. It
// takes no '+', so one is dropped first (but not "+-1" or "++1").
template <class T>
NumberRead<T> read_number(std::string_view text) {
  constexpr bool real = std::is_floating_point_v<T>;
  std::string_view s = text;
  if (s.size() > 1 && s[0] == '+' && s[1] != '+' && s[1] != '-') s.remove_prefix(1);
  const char* end = s.data() + s.size();
  NumberRead<T> r;
  std::from_chars_result res;
  if constexpr (real) res = std::from_chars(s.data(), end, r.value);
  else res = std::from_chars(s.data(), end, r.value, 10);
  if (s.empty() || res.ec == std::errc::invalid_argument || res.ptr != end) return {T(0), NumberFault::NotANumber};
  if (res.ec == std::errc::result_out_of_range) {
    if (real && underflows(s)) return {s[0] == '-' ? -T(0) : T(0), NumberFault::None, true};
    return {T(0), NumberFault::BeyondRange};
  }
  if constexpr (real)
    if (!std::isfinite(r.value)) r.fault = NumberFault::NotFinite;
  return r;
}

template <class T>
std::string number_fault_text(std::string_view text, NumberFault fault) {
  std::string quoted = "'" + std::string(text) + "'";
  switch (fault) {
    case NumberFault::None: return {};
    case NumberFault::NotANumber: return quoted + (std::is_floating_point_v<T> ? " is not a number" : " is not a whole number");
    case NumberFault::NotFinite: return quoted + " is not a finite number";
    case NumberFault::BeyondRange: return quoted + " is beyond the range of " + Numeric<T>::name + " " + Numeric<T>::range;
  }
  return {};
}

template <class T>
std::string underflow_text(std::string_view text) {
  return "'" + std::string(text) + "' underflows " + Numeric<T>::name + " (the smallest is " + Numeric<T>::smallest +
         "): it reads as 0";
}

template NumberRead<float> read_number<float>(std::string_view);
template NumberRead<double> read_number<double>(std::string_view);
template NumberRead<int> read_number<int>(std::string_view);
template NumberRead<long> read_number<long>(std::string_view);
template std::string number_fault_text<float>(std::string_view, NumberFault);
template std::string number_fault_text<double>(std::string_view, NumberFault);
template std::string number_fault_text<int>(std::string_view, NumberFault);
template std::string number_fault_text<long>(std::string_view, NumberFault);
template std::string underflow_text<float>(std::string_view);
template std::string underflow_text<double>(std::string_view);

// Decodes the UTF-8 sequence at s[i] into cp; gives its length, or 0 when it
// is not valid (truncated, overlong, a surrogate or past U+10FFFF).
static size_t decode(std::string_view s, size_t i, uint32_t& cp) {
  auto c = static_cast<unsigned char>(s[i]);
  if (c < 0x80) { cp = c; return 1; }
  size_t n;
  if ((c & 0xE0) == 0xC0) { n = 1; cp = c & 0x1Fu; }
  else if ((c & 0xF0) == 0xE0) { n = 2; cp = c & 0x0Fu; }
  else if ((c & 0xF8) == 0xF0) { n = 3; cp = c & 0x07u; }
  else return 0;
  for (size_t k = 1; k <= n; ++k) {
    if (i + k >= s.size() || !is_continuation(s[i + k])) return 0;
    cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3Fu);
  }
  static constexpr uint32_t min_cp[4] = {0, 0x80, 0x800, 0x10000};
  if (cp < min_cp[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n + 1;
}

size_t char_length(std::string_view s, size_t i) {
  uint32_t cp;
  size_t n = decode(s, i, cp);
  return n ? n : 1;
}

uint32_t code_point(std::string_view s, size_t i) {
  uint32_t cp;
  return decode(s, i, cp) ? cp : static_cast<unsigned char>(s[i]);
}

int char_width(std::string_view s, size_t i) {
  struct Range { uint32_t lo, hi; };
  static constexpr Range zero[] = {{0x0300, 0x036F}, {0x200B, 0x200F}, {0x2060, 0x2064}, {0x20D0, 0x20FF},
                                   {0xFE00, 0xFE0F}, {0xFEFF, 0xFEFF}};
  static constexpr Range wide[] = {{0x1100, 0x115F}, {0x2E80, 0x303E}, {0x3041, 0x33FF}, {0x3400, 0x4DBF},
                                   {0x4E00, 0x9FFF}, {0xA000, 0xA4CF}, {0xAC00, 0xD7A3}, {0xF900, 0xFAFF},
                                   {0xFE30, 0xFE4F}, {0xFF00, 0xFF60}, {0xFFE0, 0xFFE6}, {0x1F300, 0x1F64F},
                                   {0x1F900, 0x1F9FF}, {0x20000, 0x3FFFD}};
  uint32_t cp;
  if (decode(s, i, cp) == 0) return 1;
  auto in = [cp](const auto& ranges) {
    return std::any_of(std::begin(ranges), std::end(ranges), [cp](Range r) { return cp >= r.lo && cp <= r.hi; });
  };
  return in(zero) ? 0 : in(wide) ? 2 : 1;
}

size_t first_invalid_utf8(std::string_view s) {
  uint32_t cp;
  for (size_t i = 0; i < s.size();) {
    size_t n = s[i] == '\0' ? 0 : decode(s, i, cp);
    if (n == 0) return i;
    i += n;
  }
  return s.size();
}

}  // namespace sdf
