// Placeholder: filled by the issue-12 work on iterate.
#include <gtest/gtest.h>
