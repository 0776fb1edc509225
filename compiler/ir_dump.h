// The IR dump of a whole scene: dump_ir(ir, root, names) of ir.h for the
// distance, then one line per further root, "root NAME %a [%b %c]" (one node
// per component), in the scene's order. A scene with only a distance dumps
// exactly as dump_ir(scene.ir, scene.distance(), scene.param_names()).
#pragma once
#include <string>

#include "scene.h"

namespace sdf {

std::string dump_ir(const Scene& scene);

// The value ranges (Ir::range): each node's line of dump_ir, then "in [lo,
// hi]" (and "or NaN" where it may be NaN), then every root, distance first.
// Ranges hold at any point, time and param values in their declared ranges,
// in float and in double.
std::string dump_ranges(const Scene& scene);

}  // namespace sdf
