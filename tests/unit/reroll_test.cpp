// Placeholder: filled by the issue-12 work on reroll.
#include <gtest/gtest.h>
