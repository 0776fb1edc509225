// PNG output with libpng, written safely: to a temporary file in the same
// folder, then renamed over the target, so an interrupted write leaves any
// previous file intact.
#pragma once
#include <string>

#include "renderer.h"

namespace sdf::gl {

bool write_png(const std::string& path, const Image& image, std::string& why);

}  // namespace sdf::gl
