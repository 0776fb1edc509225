// The IR dump of a whole scene: dump_ir(ir, root, names) of ir.h for the
// distance, then one line per further root, "root NAME %a [%b %c]" (one node
// per component), in the scene's order. A scene with only a distance dumps
// exactly as dump_ir(scene.ir, scene.distance(), scene.param_names()).
#pragma once
#include <string>

#include "scene.h"

namespace sdf {

std::string dump_ir(const Scene& scene);

}  // namespace sdf
