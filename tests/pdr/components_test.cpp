// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "canyon/pdr/pdr_pipeline.hpp"

TEST(Compile, Placeholder) { SUCCEED(); }
