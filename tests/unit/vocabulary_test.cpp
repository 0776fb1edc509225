// Placeholder: filled by the issue-12 work on vocabulary.
#include <gtest/gtest.h>
