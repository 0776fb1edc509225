// placeholder: filled in by the numerics work (issue 9)
#include <gtest/gtest.h>
