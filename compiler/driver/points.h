// Points files and distance output for `sdfc eval` (and, later, `sdfc probe`).
//
// A points file holds three numbers per line separated by spaces or commas;
// '#' starts a comment; blank lines are skipped. Output is one distance per
// line in input order, %.9g for float and %.17g for double.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sdf {

template <class T>
struct Points {
  std::vector<T> x, y, z;
  size_t size() const { return x.size(); }
};

// Parses text; on the first bad line returns nullopt and sets error to
// "LINE: message".
template <class T>
std::optional<Points<T>> parse_points(std::string_view text, std::string& error);

// Parses one "X,Y,Z" (commas or spaces); false when malformed.
template <class T>
bool parse_point(std::string_view text, T& x, T& y, T& z);

// Appends one formatted distance and a newline.
template <class T>
void format_distance(T v, std::string& out);

}  // namespace sdf
