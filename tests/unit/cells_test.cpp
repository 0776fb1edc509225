// Placeholder: filled by the issue-12 work on cells.
#include <gtest/gtest.h>
