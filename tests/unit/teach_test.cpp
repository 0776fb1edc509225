// Placeholder: filled by the issue-12 work on teach.
#include <gtest/gtest.h>
