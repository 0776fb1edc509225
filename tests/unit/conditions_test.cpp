// Placeholder: filled by the issue-12 work on conditions.
#include <gtest/gtest.h>
