// PNG encoding with libpng. Takes an RGBA8 image; gives its PNG bytes, handed
// in order to a sink as they are made (so a large image is never held twice in
// memory). Where the bytes go, and how a file is replaced safely, is the
// driver's output module's business (driver/output.h).
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

#include "image.h"

namespace sdf::render {

// Called with each run of bytes; returns false to stop (the error is the sink's).
using ByteSink = std::function<bool(std::string_view bytes)>;

// False when libpng fails (why says so) or the sink refused bytes (why is
// left empty: the sink knows its own error).
bool write_png(const Image& image, const ByteSink& sink, std::string& why);

}  // namespace sdf::render
