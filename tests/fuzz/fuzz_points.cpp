// Fuzz target: the points readers of `sdfc eval` (driver/points.h).
// The first byte picks the precision and the reader; the rest is the input.
// A finding is a crash, a hang or a sanitizer report, or a reader that
// contradicts itself: text read whole and read as two pieces split at a line
// (as threads share a chunk) give different points or errors; points read
// back from their own %.9g/%.17g output change bits; an error outside the
// input; binary input streamed through PointReader in small chunks gives
// other points than decoding it whole.
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "points.h"

namespace {

void fail(const char* what, std::string_view input) {
  std::fprintf(stderr, "%s\n--- input (%zu bytes)\n%.*s\n", what, input.size(), int(input.size()), input.data());
  std::abort();
}

template <class T>
bool same_bits(const sdf::Points<T>& a, const sdf::Points<T>& b) {
  auto eq = [](T u, T v) { return (u != u && v != v) || std::memcmp(&u, &v, sizeof u) == 0; };
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!eq(a.x[i], b.x[i]) || !eq(a.y[i], b.y[i]) || !eq(a.z[i], b.z[i])) return false;
  return true;
}

// Whole, split at the line after byte `cut`, and read back from its output.
template <class T>
void check_text(std::string_view text, size_t cut) {
  sdf::PointsError whole_error, part_error;
  auto whole = sdf::parse_points<T>(text, whole_error);
  size_t lines_in = static_cast<size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  if (!whole && (whole_error.line < 1 || whole_error.line > lines_in || whole_error.col < 1 || whole_error.message.empty()))
    fail("an error outside the input", text);
  if (text.starts_with("\xEF\xBB\xBF")) return;  // parse_points alone skips the mark
  size_t nl = text.find('\n', cut % (text.size() + 1));
  size_t split = nl == std::string_view::npos ? text.size() : nl + 1;
  sdf::Points<T> parts;
  size_t first_lines = 0, second_lines = 0;
  bool ok = sdf::parse_points_into(text.substr(0, split), parts, first_lines, part_error) &&
            sdf::parse_points_into(text.substr(split), parts, second_lines, part_error);
  if (ok != bool(whole) || (ok && !same_bits(parts, *whole))) fail("split text reads differently", text);
  if (!whole) return;
  std::string out;
  for (size_t i = 0; i < whole->size(); ++i) {
    for (T v : {whole->x[i], whole->y[i], whole->z[i]}) {
      sdf::format_distance(v, out);
      out.back() = ' ';
    }
    out.back() = '\n';
  }
  sdf::PointsError again_error;
  auto again = sdf::parse_points<T>(out, again_error);
  if (!again || !same_bits(*again, *whole)) fail("points do not read back from their own output", text);
}

// Through PointReader from a memory file, chunk by chunk, against decoding
// the whole input (raw formats) or at least without contradiction (npy).
template <class T>
void check_reader(std::string_view bytes, sdf::PointFormat format, size_t max_bytes) {
  int fd = memfd_create("points", MFD_CLOEXEC);
  if (fd < 0 || write(fd, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size())) std::abort();
  std::string why;
  auto reader = sdf::PointReader::open("/proc/self/fd/" + std::to_string(fd), format, why);
  close(fd);
  if (!reader) return;
  sdf::Points<T> streamed;
  std::string_view chunk;
  size_t first = 0;
  bool ok = true;
  sdf::PointsError error;
  bool f64 = format == sdf::PointFormat::F64 || (format == sdf::PointFormat::Npy && reader->npy_f64());
  while (ok && reader->next(max_bytes, chunk, first)) ok = sdf::decode_points(chunk, f64, streamed, error);
  if (reader->error() && reader->error()->byte > bytes.size()) fail("a reader error beyond the input", bytes);
  if (format == sdf::PointFormat::Npy || !ok || reader->error()) return;
  sdf::Points<T> whole;
  size_t stride = f64 ? 24 : 12;
  if (!sdf::decode_points(bytes.substr(0, bytes.size() / stride * stride), f64, whole, error) ||
      !same_bits(streamed, whole))
    fail("streamed binary points differ from the whole input's", bytes);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  std::string_view input(reinterpret_cast<const char*>(data) + 2, size - 2);
  unsigned mode = data[0] % 8;
  size_t knob = data[1];
  if (mode == 0) check_text<float>(input, knob * 17);
  else if (mode == 1) check_text<double>(input, knob * 17);
  else if (mode == 2) check_reader<float>(input, sdf::PointFormat::F32, knob + 1);
  else if (mode == 3) check_reader<double>(input, sdf::PointFormat::F64, knob + 1);
  else if (mode == 4) check_reader<float>(input, sdf::PointFormat::Npy, knob + 1);
  else if (mode == 5) check_reader<double>(input, sdf::PointFormat::Npy, knob + 1);
  else {
    size_t need = 0;
    sdf::PointsError error;
    auto npy = sdf::read_npy_header(input, need, error);
    if (npy && npy->data_offset > input.size()) fail("an npy header longer than its input", input);
    check_text<float>(input, knob);
  }
  return 0;
}
