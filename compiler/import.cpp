// Placeholder: import resolution (issue 12).
#include "import.h"
