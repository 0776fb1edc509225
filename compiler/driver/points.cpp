#include "points.h"

#include <algorithm>
#include <charconv>

#include "source.h"

namespace sdf {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The numbers of one line, or where it goes wrong (bad = byte offset).
template <class T>
struct LineNumbers {
  T v[3];
  int count = 0;
  size_t bad = std::string_view::npos;
  std::string why;
};

// The text of the word at i, up to the next space or comma.
std::string_view word_at(std::string_view line, size_t i) {
  size_t end = i;
  while (end < line.size() && !is_space(line[end]) && line[end] != ',') ++end;
  return line.substr(i, end - i);
}

template <class T>
LineNumbers<T> read_numbers(std::string_view line) {
  LineNumbers<T> r;
  size_t i = 0;
  while (true) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (r.count > 0 && i < line.size() && line[i] == ',') {  // one comma between two numbers
      size_t comma = i++;
      while (i < line.size() && is_space(line[i])) ++i;
      if (i >= line.size() || line[i] == ',') {
        r.bad = comma;
        r.why = "a comma with no number after it";
        return r;
      }
    }
    if (i >= line.size()) return r;
    size_t start = i;
    if (r.count == 3) { r.bad = start; r.why = "a fourth number '" + std::string(word_at(line, i)) + "': a point is three numbers (x y z)"; return r; }
    std::string_view word = word_at(line, start);
    NumberRead<T> n = read_number<T>(word);
    if (n.fault == NumberFault::NotANumber || n.fault == NumberFault::BeyondRange) {
      r.bad = start;
      r.why = number_fault_text<T>(word, n.fault);
      return r;
    }
    r.v[r.count++] = n.value;  // NotFinite: nan and inf are taken as written
    i += word.size();
  }
}

// The 1-based column, in characters, of byte i of line.
size_t column(std::string_view line, size_t i) {
  size_t col = 1;
  for (size_t k = 0; k < i && k < line.size(); k += char_length(line, k)) ++col;
  return col;
}

}  // namespace

template <class T>
bool parse_point(std::string_view text, T& x, T& y, T& z, std::string* why) {
  LineNumbers<T> r = read_numbers<T>(text);
  if (r.bad == std::string_view::npos && r.count != 3) r.why = "found " + std::to_string(r.count) + " of three numbers";
  if (!r.why.empty()) {
    if (why) *why = r.why;
    return false;
  }
  x = r.v[0], y = r.v[1], z = r.v[2];
  return true;
}

template <class T>
std::optional<Points<T>> parse_points(std::string_view text, PointsError& error) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  Points<T> pts;
  size_t lines = static_cast<size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  pts.x.reserve(lines);
  pts.y.reserve(lines);
  pts.z.reserve(lines);
  size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    std::string_view data = line.substr(0, line.find('#'));
    LineNumbers<T> r = read_numbers<T>(data);
    if (r.count == 0 && r.bad == std::string_view::npos) continue;
    if (r.bad == std::string_view::npos && r.count != 3) {
      size_t last = data.find_last_not_of(" \t\r");
      r.bad = last + 1;
      r.why = "expected three numbers (x y z, separated by spaces or commas), found " + std::to_string(r.count);
    }
    if (r.bad != std::string_view::npos) {
      error = {line_no, column(line, r.bad), r.why};
      return std::nullopt;
    }
    pts.x.push_back(r.v[0]);
    pts.y.push_back(r.v[1]);
    pts.z.push_back(r.v[2]);
  }
  return pts;
}

template <class T>
void format_distance(T v, std::string& out) {
  if (v != v) {  // one spelling for every NaN, whatever its sign bit
    out.append("nan\n");
    return;
  }
  char buf[40];
  constexpr int precision = sizeof(T) == 4 ? 9 : 17;
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision);
  out.append(buf, r.ptr);
  out.push_back('\n');
}

template std::optional<Points<float>> parse_points<float>(std::string_view, PointsError&);
template std::optional<Points<double>> parse_points<double>(std::string_view, PointsError&);
template bool parse_point<float>(std::string_view, float&, float&, float&, std::string*);
template bool parse_point<double>(std::string_view, double&, double&, double&, std::string*);
template void format_distance<float>(float, std::string&);
template void format_distance<double>(double, std::string&);

}  // namespace sdf
