// libsdfc's inside: what a public Scene holds, shared by the API's files.
// Never installed: the public headers only forward-declare Scene::Impl.
#pragma once
#include <string>
#include <vector>

#include "compile.h"
#include "sdfc/compile.h"
#include "tape.h"

namespace sdfc {

struct Scene::Impl {
  sdf::Compilation c;  // c.scene is set: only a clean compile makes a Scene
  sdf::Tape tape;      // the distance, for evaluate()
  std::vector<Param> params;
  std::string name;
};

// The frame's param values over the scene's defaults, in the scene's order;
// an error message (values unspecified) for an unknown name, a value out of
// range or a time that is not a finite float.
std::string frame_values(const Scene& scene, const Frame& frame, std::vector<double>& values);

}  // namespace sdfc
