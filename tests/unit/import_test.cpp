// Placeholder: filled by the issue-12 work on import.
#include <gtest/gtest.h>
