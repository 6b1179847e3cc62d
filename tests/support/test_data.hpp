// SPDX-License-Identifier: MIT
/// @file test_data.hpp
/// Constants shared by the tests: where the bundled data are, and units. One definition here, so
/// that the test files of one executable can be compiled as one unit (tests/CMakeLists.txt).
#pragma once

#include <string>

namespace canyon::test {

/// The bundled data folder of the source tree; CMake sets CANYON_DATA_DIR for every test.
inline const std::string kData = CANYON_DATA_DIR;

/// Degrees to radians.
inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Agreement asked of same-definition pseudorange comparisons between readers: integer-nanosecond
/// arithmetic leaves only the double rounding of a ~2e7 m value (~4e-9 m), so 1 mm is generous.
inline constexpr double kMillimetre = 1e-3;

}  // namespace canyon::test
