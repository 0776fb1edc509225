// Points in and distances out for `sdfc eval` (and `sdfc probe`).
//
// Text: a points file holds three numbers per line separated by spaces or
// commas; '#' starts a comment; blank lines are skipped; a UTF-8 byte order
// mark at the start is skipped. Numbers are read by read_number (source.h) as
// T, the precision they are evaluated in: one too small for T reads as the
// nearest T (a denormal or a zero of its sign), one too large for T is an
// error, and "nan", "inf" and "-inf" are taken as written (to see what the
// field does there). Output is one distance per line in input order, %.9g for
// float and %.17g for double.
//
// Binary: f32 and f64 are raw little-endian x, y, z triples in (12 or 24
// bytes a point) and one value per point out; npy is numpy's .npy format (an
// (N, 3) C-order array of '<f4' or '<f8' in, an (N,) array of the evaluation's
// type out). A binary value too large for T is an error as in text; nan and
// inf are taken as they are. Errors in binary input name the byte offset.
//
// PointReader streams an input a chunk at a time (bounded memory for any
// input size); the parse and encode functions work on one chunk, or a piece of
// one, so that threads can share a chunk.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sdf {

template <class T>
struct Points {
  std::vector<T> x, y, z;
  size_t size() const { return x.size(); }
  void clear() { x.clear(), y.clear(), z.clear(); }
};

enum class PointFormat : uint8_t { Text, F32, F64, Npy };

// "text", "f32", "f64", "npy" -> the format; nullopt for another name.
std::optional<PointFormat> point_format_named(std::string_view name);
// Bytes a point takes in a raw binary input (F32 12, F64 24); 0 for text.
size_t point_stride(PointFormat format, bool npy_f64 = false);

// Where an input is wrong: 1-based line and column (in characters) in text;
// for binary input, line 0 and the byte offset.
struct PointsError {
  size_t line = 0, col = 0;
  size_t byte = 0;
  std::string message;
};
// "FILE:LINE:COL: error: MESSAGE" or "FILE: error: at byte B: MESSAGE".
std::string points_error_text(const std::string& file, const PointsError& error);

// A line of a points file is at most this long (a line with no end in sight,
// such as /dev/zero read as text, is an error, not unbounded memory).
inline constexpr size_t kMaxPointsLine = size_t{1} << 20;  // 1 MiB

// Parses a whole text; on the first bad line returns nullopt and fills error.
template <class T>
std::optional<Points<T>> parse_points(std::string_view text, PointsError& error);
// Parses text (whole lines, the first numbered 1) onto pts; lines gets their
// count. False on the first bad line, with error (its line relative).
template <class T>
bool parse_points_into(std::string_view text, Points<T>& pts, size_t& lines, PointsError& error);

// Parses one "X,Y,Z" (commas or spaces), read as a line of a points file;
// false when it is not one, with what is wrong in *why when given.
template <class T>
bool parse_point(std::string_view text, T& x, T& y, T& z, std::string* why = nullptr);

// Decodes whole raw triples (f32, or f64 when f64) onto pts; false at the
// first value too large for T, with error.byte relative to bytes.
template <class T>
bool decode_points(std::string_view bytes, bool f64, Points<T>& pts, PointsError& error);

// Appends one formatted distance and a newline.
template <class T>
void format_distance(T v, std::string& out);
// Appends n distances in format (text lines, raw f32 or f64 values, or the
// npy array's data: values of type T).
template <class T>
void encode_distances(const T* v, size_t n, PointFormat format, std::string& out);

// The npy array an input holds.
struct NpyArray {
  size_t data_offset = 0;  // where the data begins
  bool f64 = false;        // '<f8' (else '<f4')
  size_t rows = 0;         // N of the shape (N, 3)
};
// Reads an npy header from the start of head; nullopt with error (its byte)
// when it is not an (N, 3) little-endian C-order f4/f8 array. need is set to
// the bytes the header takes when head is too short to hold it all.
std::optional<NpyArray> read_npy_header(std::string_view head, size_t& need, PointsError& error);
// The header of an (n,) npy array of f4, or f8 when f64.
std::string npy_header(bool f64, size_t n);

// Reads points from a file or standard input a chunk at a time.
class PointReader {
 public:
  // Opens path ("-" for standard input) in format; without a format, npy
  // when the name ends in ".npy" or the input starts with npy's magic, else
  // text. Nullptr and why (the system's reason) when it cannot be opened.
  static std::unique_ptr<PointReader> open(const std::string& path, std::optional<PointFormat> format,
                                           std::string& why);
  ~PointReader();
  PointReader(const PointReader&) = delete;
  PointReader& operator=(const PointReader&) = delete;

  PointFormat format() const { return format_; }
  // For npy input, whether its values are f8.
  bool npy_f64() const { return npy_.f64; }
  // The number of points when known before reading them (npy, or a raw
  // binary regular file).
  std::optional<size_t> count() const { return count_; }
  // The next chunk of about max_bytes holding whole lines (text) or whole
  // points (binary), and the offset of its first byte in the input; false at
  // the end or on an error (then error() is set).
  bool next(size_t max_bytes, std::string_view& chunk, size_t& first_byte);
  const std::optional<PointsError>& error() const { return error_; }

 private:
  PointReader() = default;
  bool start(const std::string& path, std::optional<PointFormat> format);
  bool fill(size_t want);
  bool fail(size_t byte, std::string message);
  bool next_text(size_t max_bytes, std::string_view& chunk);
  bool next_binary(size_t max_bytes, std::string_view& chunk);

  int fd_ = -1;
  bool own_fd_ = false, eof_ = false;
  PointFormat format_ = PointFormat::Text;
  NpyArray npy_;
  std::optional<size_t> count_;
  std::string buf_;       // bytes read and not yet handed out
  size_t taken_ = 0;      // bytes of buf_ handed out by the last next()
  size_t offset_ = 0;     // the input offset of buf_[0]
  size_t data_left_ = 0;  // npy: bytes of data still expected
  size_t lines_ = 0;      // text: lines handed out
  std::optional<PointsError> error_;
};

}  // namespace sdf
