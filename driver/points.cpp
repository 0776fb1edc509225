#include "points.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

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

std::string too_long_line() {
  return "a line longer than the limit of " + std::to_string(kMaxPointsLine >> 20) + " MiB for a line of a points file";
}

// The 1-based column, in characters, of byte i of line.
size_t column(std::string_view line, size_t i) {
  size_t col = 1;
  for (size_t k = 0; k < i && k < line.size(); k += char_length(line, k)) ++col;
  return col;
}

}  // namespace

static_assert(std::endian::native == std::endian::little, "binary points are read and written as the host's bytes");

std::optional<PointFormat> point_format_named(std::string_view name) {
  if (name == "text") return PointFormat::Text;
  if (name == "f32") return PointFormat::F32;
  if (name == "f64") return PointFormat::F64;
  if (name == "npy") return PointFormat::Npy;
  return std::nullopt;
}

size_t point_stride(PointFormat format, bool npy_f64) {
  switch (format) {
    case PointFormat::Text: return 0;
    case PointFormat::F32: return 12;
    case PointFormat::F64: return 24;
    case PointFormat::Npy: return npy_f64 ? 24 : 12;
  }
  return 0;
}

std::string points_error_text(const std::string& file, const PointsError& e) {
  if (e.line) return file + ":" + std::to_string(e.line) + ":" + std::to_string(e.col) + ": error: " + e.message;
  return file + ": error: at byte " + std::to_string(e.byte) + ": " + e.message;
}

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

template <class T>
bool parse_points_into(std::string_view text, Points<T>& pts, size_t& lines, PointsError& error) {
  size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.size() > kMaxPointsLine) {
      error = {line_no, 1, 0, too_long_line()};
      return false;
    }
    std::string_view data = line.substr(0, line.find('#'));
    LineNumbers<T> r = read_numbers<T>(data);
    if (r.count == 0 && r.bad == std::string_view::npos) continue;
    if (r.bad == std::string_view::npos && r.count != 3) {
      size_t last = data.find_last_not_of(" \t\r");
      r.bad = last + 1;
      r.why = "expected three numbers (x y z, separated by spaces or commas), found " + std::to_string(r.count);
    }
    if (r.bad != std::string_view::npos) {
      error = {line_no, column(line, r.bad), 0, r.why};
      return false;
    }
    pts.x.push_back(r.v[0]);
    pts.y.push_back(r.v[1]);
    pts.z.push_back(r.v[2]);
  }
  lines = line_no;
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
  if (!parse_points_into(text, pts, lines, error)) return std::nullopt;
  return pts;
}

// ---- binary

template <class S, class T>
bool decode_as(std::string_view bytes, Points<T>& pts, PointsError& error) {
  size_t n = bytes.size() / (3 * sizeof(S)), base = pts.size();
  pts.x.resize(base + n), pts.y.resize(base + n), pts.z.resize(base + n);
  T* dst[3] = {pts.x.data() + base, pts.y.data() + base, pts.z.data() + base};
  for (size_t i = 0; i < n; ++i) {
    S v[3];
    std::memcpy(v, bytes.data() + i * sizeof v, sizeof v);
    for (int k = 0; k < 3; ++k) {
      if (sizeof(S) > sizeof(T) && std::isfinite(v[k]) && std::fabs(v[k]) > std::numeric_limits<T>::max()) {
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v[k]));
        error = {0, 0, i * sizeof v + static_cast<size_t>(k) * sizeof(S), number_fault_text<T>(buf, NumberFault::BeyondRange)};
        pts.x.resize(base + i), pts.y.resize(base + i), pts.z.resize(base + i);
        return false;
      }
      dst[k][i] = static_cast<T>(v[k]);
    }
  }
  return true;
}

template <class T>
bool decode_points(std::string_view bytes, bool f64, Points<T>& pts, PointsError& error) {
  return f64 ? decode_as<double>(bytes, pts, error) : decode_as<float>(bytes, pts, error);
}

template <class S, class T>
void append_as(const T* v, size_t n, std::string& out) {
  size_t base = out.size();
  out.resize(base + n * sizeof(S));
  for (size_t i = 0; i < n; ++i) {
    S s = static_cast<S>(v[i]);
    std::memcpy(out.data() + base + i * sizeof(S), &s, sizeof(S));
  }
}

template <class T>
void encode_distances(const T* v, size_t n, PointFormat format, std::string& out) {
  switch (format) {
    case PointFormat::Text:
      for (size_t i = 0; i < n; ++i) format_distance(v[i], out);
      return;
    case PointFormat::F32: return append_as<float>(v, n, out);
    case PointFormat::F64: return append_as<double>(v, n, out);
    case PointFormat::Npy: return append_as<T>(v, n, out);
  }
}

// ---- npy

namespace {

// A cursor over the header's dict literal, {'descr': '<f4', 'fortran_order':
// False, 'shape': (N, 3), }, with the byte offset of each fault.
struct NpyDict {
  std::string_view s;
  size_t at = 0, base = 0;
  PointsError* error = nullptr;
  std::string descr = {};
  std::optional<bool> fortran = {};
  std::optional<std::vector<size_t>> shape = {};

  bool fail(std::string why) {
    *error = {0, 0, base + at, "the npy header: " + why};
    return false;
  }
  void skip() { while (at < s.size() && (s[at] == ' ' || s[at] == '\n' || s[at] == '\t')) ++at; }
  bool eat(char c) {
    skip();
    if (at < s.size() && s[at] == c) return ++at, true;
    return false;
  }
  bool quoted(std::string& out) {
    skip();
    if (at >= s.size() || (s[at] != '\'' && s[at] != '"')) return fail("expected a quoted string");
    size_t end = s.find(s[at], at + 1);
    if (end == std::string_view::npos) return fail("a string with no end");
    out = std::string(s.substr(at + 1, end - at - 1));
    at = end + 1;
    return true;
  }
  bool boolean(std::optional<bool>& out) {
    skip();
    for (bool v : {true, false}) {
      std::string_view word = v ? "True" : "False";
      if (s.substr(at).starts_with(word)) return out = v, at += word.size(), true;
    }
    return fail("expected True or False");
  }
  bool tuple(std::optional<std::vector<size_t>>& out) {
    if (!eat('(')) return fail("expected a shape such as (N, 3)");
    out.emplace();
    while (!eat(')')) {
      skip();
      size_t v = 0;
      auto r = std::from_chars(s.data() + at, s.data() + s.size(), v);
      if (r.ec != std::errc() || out->size() == 8) return fail("expected a whole number in the shape");
      at = static_cast<size_t>(r.ptr - s.data());
      out->push_back(v);
      if (!eat(',') && !(skip(), at < s.size() && s[at] == ')')) return fail("expected ',' or ')' in the shape");
    }
    return true;
  }
  bool entry() {
    std::string key;
    size_t key_at = (skip(), at);
    if (!quoted(key)) return false;
    if (!eat(':')) return fail("expected ':' after '" + key + "'");
    if (key == "descr") return quoted(descr);
    if (key == "fortran_order") return boolean(fortran);
    if (key == "shape") return tuple(shape);
    at = key_at;
    return fail("an unknown key '" + key + "'");
  }
  bool parse() {
    if (!eat('{')) return fail("expected '{'");
    while (!eat('}')) {
      if (!entry()) return false;
      if (!eat(',') && !(skip(), at < s.size() && s[at] == '}')) return fail("expected ',' or '}'");
    }
    skip();
    if (at != s.size()) return fail("text after the dict");
    return true;
  }
};

std::string shape_text(const std::vector<size_t>& shape) {
  std::string t = "(";
  for (size_t i = 0; i < shape.size(); ++i) t += (i ? ", " : "") + std::to_string(shape[i]);
  return t + (shape.size() == 1 ? ",)" : ")");
}

uint32_t little_endian(std::string_view b, size_t at, size_t n) {
  uint32_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= uint32_t{static_cast<unsigned char>(b[at + i])} << (8 * i);
  return v;
}

}  // namespace

std::optional<NpyArray> read_npy_header(std::string_view head, size_t& need, PointsError& error) {
  need = 0;
  auto fail = [&](size_t byte, std::string why) { error = {0, 0, byte, std::move(why)}; return std::nullopt; };
  if (head.size() < 10) return need = 10, std::nullopt;
  if (!head.starts_with("\x93NUMPY")) return fail(0, "not an npy file (it does not start with \\x93NUMPY)");
  int major = static_cast<unsigned char>(head[6]);
  if (major < 1 || major > 3) return fail(6, "npy format version " + std::to_string(major) + " (sdfc reads 1, 2 and 3)");
  size_t len_bytes = major == 1 ? 2 : 4, start = 8 + len_bytes;
  if (head.size() < start) return need = start, std::nullopt;
  size_t len = little_endian(head, 8, len_bytes);
  if (len > 65536) return fail(8, "a header of " + std::to_string(len) + " bytes (sdfc reads headers up to 65536 bytes)");
  if (head.size() < start + len) return need = start + len, std::nullopt;
  NpyDict d{.s = head.substr(start, len), .base = start, .error = &error};
  if (!d.parse()) return std::nullopt;
  if (d.descr.empty() || !d.fortran || !d.shape) return fail(start, "the npy header lacks 'descr', 'fortran_order' or 'shape'");
  if (d.descr != "<f4" && d.descr != "<f8")
    return fail(start, "the npy header: dtype '" + d.descr + "': sdfc reads little-endian float32 or float64 ('<f4', '<f8')");
  if (*d.fortran) return fail(start, "the npy header: a Fortran-order array: write it in C order (numpy.ascontiguousarray)");
  if (d.shape->size() != 2 || (*d.shape)[1] != 3)
    return fail(start, "the npy header: shape " + shape_text(*d.shape) + ": sdfc reads points as an (N, 3) array");
  return NpyArray{.data_offset = start + len, .f64 = d.descr == "<f8", .rows = (*d.shape)[0]};
}

std::string npy_header(bool f64, size_t n) {
  std::string dict = std::string("{'descr': '") + (f64 ? "<f8" : "<f4") + "', 'fortran_order': False, 'shape': (" +
                     std::to_string(n) + ",), }";
  size_t total = 10 + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict.push_back('\n');
  std::string h = "\x93NUMPY\x01";
  h.push_back('\0');
  h.push_back(static_cast<char>(dict.size() & 0xFF));
  h.push_back(static_cast<char>(dict.size() >> 8));
  return h + dict;
}

// ---- the reader

std::unique_ptr<PointReader> PointReader::open(const std::string& path, std::optional<PointFormat> format,
                                               std::string& why) {
  std::unique_ptr<PointReader> r(new PointReader);
  if (path == "-") {
    r->fd_ = 0;
  } else {
    r->fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (r->fd_ < 0) return why = std::strerror(errno), nullptr;
    r->own_fd_ = true;
  }
  if (!format && path.size() > 4 && path.ends_with(".npy")) format = PointFormat::Npy;
  if (!r->start(path, format) && !r->error_) return why = std::strerror(errno), nullptr;
  return r;
}

PointReader::~PointReader() {
  if (own_fd_) ::close(fd_);
}

// Reads until buf_ holds want bytes or the input ends; false on a read error.
bool PointReader::fill(size_t want) {
  while (!eof_ && buf_.size() < want) {
    size_t have = buf_.size();
    buf_.resize(std::max(want, have + 65536));
    ssize_t n = ::read(fd_, buf_.data() + have, buf_.size() - have);
    if (n < 0 && errno == EINTR) n = 0;
    else if (n < 0) return buf_.resize(have), fail(offset_ + have, std::string("cannot read: ") + std::strerror(errno));
    else if (n == 0) eof_ = true;
    buf_.resize(have + static_cast<size_t>(n));
  }
  return true;
}

bool PointReader::fail(size_t byte, std::string message) {
  if (!error_) error_ = PointsError{0, 0, byte, std::move(message)};
  return false;
}

// Detects the format (npy's magic) and reads an npy header.
bool PointReader::start(const std::string& path, std::optional<PointFormat> format) {
  if (!fill(6)) return false;
  if (!format) format = std::string_view(buf_).starts_with("\x93NUMPY") ? PointFormat::Npy : PointFormat::Text;
  format_ = *format;
  struct stat st;
  if (format_ != PointFormat::Text && format_ != PointFormat::Npy && path != "-" && ::fstat(fd_, &st) == 0 &&
      S_ISREG(st.st_mode))
    count_ = static_cast<size_t>(st.st_size) / point_stride(format_);
  if (format_ == PointFormat::Text && std::string_view(buf_).starts_with("\xEF\xBB\xBF")) buf_.erase(0, 3), offset_ = 3;
  if (format_ != PointFormat::Npy) return true;
  size_t need = 10;
  PointsError e;
  while (true) {
    if (!fill(need)) return false;
    std::optional<NpyArray> a = read_npy_header(buf_, need, e);
    if (a) {
      npy_ = *a;
      break;
    }
    if (!need) return error_ = e, true;
    if (buf_.size() < need && eof_) return fail(buf_.size(), "the input ends inside the npy header"), true;
  }
  count_ = npy_.rows;
  if (npy_.rows > SIZE_MAX / 24) return fail(8, "an array of more points than memory can address"), true;
  data_left_ = npy_.rows * point_stride(format_, npy_.f64);
  buf_.erase(0, npy_.data_offset);
  offset_ = npy_.data_offset;
  return true;
}

bool PointReader::next(size_t max_bytes, std::string_view& chunk, size_t& first_byte) {
  if (error_) return false;
  buf_.erase(0, taken_);
  offset_ += taken_;
  taken_ = 0;
  first_byte = offset_;
  bool more = format_ == PointFormat::Text ? next_text(max_bytes, chunk) : next_binary(max_bytes, chunk);
  taken_ = chunk.size();
  return more && !chunk.empty();
}

bool PointReader::next_text(size_t max_bytes, std::string_view& chunk) {
  max_bytes = std::max(max_bytes, kMaxPointsLine + 1);
  if (!fill(max_bytes)) return false;
  std::string_view b(buf_);
  size_t cut = eof_ ? b.size() : b.rfind('\n') + 1;  // rfind npos + 1 == 0
  if (cut == 0 && !eof_) {
    error_ = PointsError{lines_ + 1, 1, 0, too_long_line()};
    return false;
  }
  chunk = b.substr(0, cut);
  lines_ += static_cast<size_t>(std::count(chunk.begin(), chunk.end(), '\n'));
  return true;
}

bool PointReader::next_binary(size_t max_bytes, std::string_view& chunk) {
  size_t stride = point_stride(format_, npy_.f64);
  bool npy = format_ == PointFormat::Npy;
  size_t want = std::max(stride, max_bytes / stride * stride);
  if (npy) want = std::min(want, data_left_);
  if (!fill(want)) return false;
  size_t have = npy ? std::min(buf_.size(), data_left_) : buf_.size();
  size_t whole = have / stride * stride;
  if (whole == 0 && eof_ && have > 0)
    return fail(offset_, "the input ends " + std::to_string(have) + " bytes into a point (a point is " +
                             std::to_string(stride) + " bytes: x, y, z)");
  if (npy && whole == 0 && data_left_ > 0 && eof_)
    return fail(offset_, "the input ends " + std::to_string(data_left_ / stride) + " points before the " +
                             std::to_string(npy_.rows) + " its npy header declares");
  if (npy && data_left_ == 0 && (fill(1), !buf_.empty()))
    return fail(offset_, "bytes after the " + std::to_string(npy_.rows) + " points the npy header declares");
  if (npy) data_left_ -= whole;
  chunk = std::string_view(buf_).substr(0, whole);
  return true;
}

template std::optional<Points<float>> parse_points<float>(std::string_view, PointsError&);
template std::optional<Points<double>> parse_points<double>(std::string_view, PointsError&);
template bool parse_point<float>(std::string_view, float&, float&, float&, std::string*);
template bool parse_point<double>(std::string_view, double&, double&, double&, std::string*);
template void format_distance<float>(float, std::string&);
template void format_distance<double>(double, std::string&);
template bool parse_points_into<float>(std::string_view, Points<float>&, size_t&, PointsError&);
template bool parse_points_into<double>(std::string_view, Points<double>&, size_t&, PointsError&);
template bool decode_points<float>(std::string_view, bool, Points<float>&, PointsError&);
template bool decode_points<double>(std::string_view, bool, Points<double>&, PointsError&);
template void encode_distances<float>(const float*, size_t, PointFormat, std::string&);
template void encode_distances<double>(const double*, size_t, PointFormat, std::string&);

}  // namespace sdf
