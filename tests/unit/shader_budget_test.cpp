// Placeholder: filled in by the commit that adds these tests.
#include <gtest/gtest.h>
