// libsdfc: sdfc as a C++ library. Compile a scene (compile.h), evaluate its
// distance at points (eval.h), emit a shader target's source (emit.h),
// render an image (render.h). Link with sdfc::sdfc (CMake: find_package(sdfc))
// or `pkg-config --cflags --libs sdfc`.
#pragma once
#include "sdfc/compile.h"
#include "sdfc/emit.h"
#include "sdfc/eval.h"
#include "sdfc/render.h"
