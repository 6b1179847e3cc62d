// SPDX-License-Identifier: MIT
#include "canyon/io/imu_csv.hpp"
#include "canyon/io/rtklib_pos.hpp"
#include <gtest/gtest.h>

#include "canyon/pdr/pdr_pipeline.hpp"

TEST(Compile, Placeholder) { SUCCEED(); }
