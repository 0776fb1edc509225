// Points files and distance output for `sdfc eval` (and, later, `sdfc probe`).
//
// A points file holds three numbers per line separated by spaces or commas;
// '#' starts a comment; blank lines are skipped; a UTF-8 byte order mark at
// the start is skipped. Numbers are read by read_number (source.h) as T, the
// precision they are evaluated in: one too small for T reads as the nearest
// T (a denormal or a zero of its sign), one too large for T is an error, and
// "nan", "inf" and "-inf" are taken as written (to see what the field does
// there). Output is one distance per line in input order, %.9g for float and
// %.17g for double.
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

// Where a points file is wrong: 1-based line and column (in characters).
struct PointsError {
  size_t line = 0, col = 0;
  std::string message;
};

// Parses text; on the first bad line returns nullopt and fills error.
template <class T>
std::optional<Points<T>> parse_points(std::string_view text, PointsError& error);

// Parses one "X,Y,Z" (commas or spaces), read as a line of a points file;
// false when it is not one, with what is wrong in *why when given.
template <class T>
bool parse_point(std::string_view text, T& x, T& y, T& z, std::string* why = nullptr);

// Appends one formatted distance and a newline.
template <class T>
void format_distance(T v, std::string& out);

}  // namespace sdf
