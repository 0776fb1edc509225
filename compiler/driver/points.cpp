#include "points.h"

#include <algorithm>
#include <charconv>
#include <limits>

namespace sdf {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// Reads up to three numbers from a line; returns how many, or -1 on junk.
template <class T>
int read_numbers(std::string_view line, T out[3]) {
  size_t i = 0;
  int n = 0;
  while (true) {
    while (i < line.size() && (is_space(line[i]) || (n > 0 && line[i] == ','))) ++i;
    if (i >= line.size()) return n;
    if (n == 3) return -1;
    if (line[i] == '+' && i + 1 < line.size() && line[i + 1] != '-') ++i;  // from_chars takes no '+'
    const char* begin = line.data() + i;
    auto [ptr, ec] = std::from_chars(begin, line.data() + line.size(), out[n]);
    if (ec == std::errc::result_out_of_range) {
      out[n] = *begin == '-' ? -std::numeric_limits<T>::infinity() : std::numeric_limits<T>::infinity();
      // from_chars leaves ptr past the number even when it is out of range
    } else if (ec != std::errc()) {
      return -1;
    }
    i = static_cast<size_t>(ptr - line.data());
    ++n;
    if (i < line.size() && !is_space(line[i]) && line[i] != ',') return -1;
  }
}

}  // namespace

template <class T>
bool parse_point(std::string_view text, T& x, T& y, T& z) {
  T v[3];
  if (read_numbers(text, v) != 3) return false;
  x = v[0], y = v[1], z = v[2];
  return true;
}

template <class T>
std::optional<Points<T>> parse_points(std::string_view text, std::string& error) {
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
    if (size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    T v[3];
    int n = read_numbers(line, v);
    if (n == 0) continue;
    if (n != 3) {
      error = std::to_string(line_no) + ": expected three numbers (x y z, separated by spaces or commas)";
      return std::nullopt;
    }
    pts.x.push_back(v[0]);
    pts.y.push_back(v[1]);
    pts.z.push_back(v[2]);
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

template std::optional<Points<float>> parse_points<float>(std::string_view, std::string&);
template std::optional<Points<double>> parse_points<double>(std::string_view, std::string&);
template bool parse_point<float>(std::string_view, float&, float&, float&);
template bool parse_point<double>(std::string_view, double&, double&, double&);
template void format_distance<float>(float, std::string&);
template void format_distance<double>(double, std::string&);

}  // namespace sdf
