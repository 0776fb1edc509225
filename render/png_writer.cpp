#include "png_writer.h"

#include <png.h>

namespace sdf::render {

namespace {

struct SinkState {
  const ByteSink* sink;
  bool refused = false;
};

// After a refusal the rest is dropped, rather than longjmp out of C++ code.
void on_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* state = static_cast<SinkState*>(png_get_io_ptr(png));
  if (!state->refused) state->refused = !(*state->sink)(std::string_view(reinterpret_cast<const char*>(data), n));
}

void on_flush(png_structp) {}

// libpng reports its own errors by longjmp: nothing here changes after setjmp.
bool encode(const Image& image, SinkState& state) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, &state, on_bytes, on_flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height && !state.refused; ++y)
    png_write_row(png, image.rgba.data() + static_cast<size_t>(y) * static_cast<size_t>(image.width) * 4);
  if (!state.refused) png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

bool write_png(const Image& image, const ByteSink& sink, std::string& why) {
  SinkState state{&sink};
  if (!encode(image, state)) {
    why = "libpng failed to encode the image";
    return false;
  }
  return !state.refused;
}

}  // namespace sdf::render
