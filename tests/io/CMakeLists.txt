# SPDX-License-Identifier: MIT
# Tests of canyon::io readers. Some bundled data are kept .xz to stay small; they are decompressed
# once at configure time into the build tree (CANYON_IO_XZ_DIR) with the system's xz.
find_program(CANYON_XZ xz)
set(CANYON_IO_XZ_DIR "${CMAKE_CURRENT_BINARY_DIR}/data")
file(MAKE_DIRECTORY "${CANYON_IO_XZ_DIR}")
set(_io_xz_files
  "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz"
  "nagoya-septentrio-static/rover.obs.xz")
set(_io_have_xz 1)
foreach(_f ${_io_xz_files})
  get_filename_component(_name "${_f}" NAME_WE)
  get_filename_component(_ext "${_f}" EXT)
  string(REGEX REPLACE "\\.xz$" "" _plain "${_f}")
  get_filename_component(_plain_name "${_plain}" NAME)
  set(_out "${CANYON_IO_XZ_DIR}/${_plain_name}")
  if(CANYON_XZ AND NOT EXISTS "${_out}")
    execute_process(COMMAND "${CANYON_XZ}" -dc "${CANYON_DATA_DIR}/${_f}" OUTPUT_FILE "${_out}" RESULT_VARIABLE _rc)
    if(NOT _rc EQUAL 0)
      file(REMOVE "${_out}")
      message(WARNING "canyon io tests: could not decompress ${_f}")
    endif()
  endif()
  if(NOT EXISTS "${_out}")
    set(_io_have_xz 0)
  endif()
endforeach()

canyon_add_test(io_csv_test csv_test.cpp)
canyon_add_test(io_rinex_obs_test rinex_obs_test.cpp)
target_compile_definitions(io_rinex_obs_test PRIVATE CANYON_IO_XZ_DIR="${CANYON_IO_XZ_DIR}"
                           CANYON_IO_HAVE_XZ=${_io_have_xz})
canyon_add_test(io_android_gnss_logger_test android_gnss_logger_test.cpp)
canyon_add_test(io_gsdc_test gsdc_test.cpp)
canyon_add_test(io_robustness_test robustness_test.cpp)
