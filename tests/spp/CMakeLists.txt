# SPDX-License-Identifier: MIT
# Tests of canyon::gnss single-point positioning (include/canyon/gnss/spp.hpp) on the bundled static
# datasets and the GSDC 2021 Pixel 5 drive, plus spp_compare, the tool compare_rnx2rtkp.sh uses to put
# canyon's SPP side by side with RTKLIB's rnx2rtkp. The .xz observation files are decompressed once at
# configure time into the build tree (CANYON_SPP_XZ_DIR) with the system's xz.
find_program(CANYON_XZ xz)
set(CANYON_SPP_XZ_DIR "${CMAKE_CURRENT_BINARY_DIR}/data")
file(MAKE_DIRECTORY "${CANYON_SPP_XZ_DIR}")
set(_spp_have_xz 1)
foreach(_f "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz" "nagoya-septentrio-static/rover.obs.xz")
  string(REGEX REPLACE "\\.xz$" "" _plain "${_f}")
  get_filename_component(_plain_name "${_plain}" NAME)
  set(_out "${CANYON_SPP_XZ_DIR}/${_plain_name}")
  if(CANYON_XZ AND NOT EXISTS "${_out}")
    execute_process(COMMAND "${CANYON_XZ}" -dc "${CANYON_DATA_DIR}/${_f}" OUTPUT_FILE "${_out}" RESULT_VARIABLE _rc)
    if(NOT _rc EQUAL 0)
      file(REMOVE "${_out}")
      message(WARNING "canyon spp tests: could not decompress ${_f}")
    endif()
  endif()
  if(NOT EXISTS "${_out}")
    set(_spp_have_xz 0)
  endif()
endforeach()

canyon_add_test(spp_test spp_test.cpp)
target_compile_definitions(spp_test PRIVATE CANYON_SPP_XZ_DIR="${CANYON_SPP_XZ_DIR}" CANYON_SPP_HAVE_XZ=${_spp_have_xz})

# Not a test: prints canyon's (and optionally rnx2rtkp's) statistics for one dataset.
add_executable(spp_compare spp_compare.cpp)
target_link_libraries(spp_compare PRIVATE canyon::canyon canyon_dev_flags)
target_include_directories(spp_compare PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(spp_compare PRIVATE CANYON_DATA_DIR="${CANYON_DATA_DIR}" CANYON_SPP_XZ_DIR="${CANYON_SPP_XZ_DIR}")
