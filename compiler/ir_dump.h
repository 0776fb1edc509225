// The IR dump of a whole scene: dump_ir(ir, root, names) of ir.h for the
// distance, then one line per further root, "root NAME %a [%b %c]" (one node
// per component), in the scene's order. A scene with only a distance dumps
// exactly as dump_ir(scene.ir, scene.distance(), scene.param_names()).
//
// Values are named by node id (`%7`), the IR's identity, which the line
// table, `sdfc trace` and `dump --stage ranges` name too. The dump lists
// every node in id order, so the names are already dense in dump order and
// there is no other numbering to give a golden; a lowering that adds a node
// renumbers the nodes after it, which is why only a few small examples keep
// a whole IR golden (tests/unit/goldens.h) and the rest are pinned by
// `// ir-contains:` lines (tests/lang/emit). The GLSL emitter, whose output
// is several functions, names values locally per function instead (glsl.h).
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
