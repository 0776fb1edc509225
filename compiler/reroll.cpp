// Placeholder: loop re-rolling for the GLSL emitter (issue 12).
#include "reroll.h"
