// PNG output with libpng, written safely: to a temporary file in the same
// folder, then renamed over the target, so an interrupted write leaves any
// previous file intact.
#pragma once
#include <string>

#include "renderer.h"

namespace sdf::gl {

bool write_png(const std::string& path, const Image& image, std::string& why);

// A hidden temporary name in the folder of path ("dir/.name.sdfc-PID.tmp"),
// for writes that finish with a rename over path.
std::string temp_path_beside(const std::string& path);

}  // namespace sdf::gl
