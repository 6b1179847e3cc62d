# SPDX-License-Identifier: MIT
# Fuzz targets of canyon's readers (fuzz_<target>.cpp, each an LLVMFuzzerTestOneInput checking the
# contract of fuzz_contract.hpp). Always: one replay executable per target, run by ctest on the seed
# corpus (corpus/<target>/) and on every input that once broke a reader (regressions/<target>/).
# With CANYON_BUILD_FUZZERS (clang only): the libFuzzer binaries canyon_fuzz_<target>, built with
# AddressSanitizer + UndefinedBehaviorSanitizer; scripts/fuzz.sh builds and runs them.
set(CANYON_FUZZ_TARGETS rinex_obs rinex_nav android_log gsdc_device_gnss csv_readers config)
find_package(nlohmann_json 3 QUIET)

# the replay driver is the same for every target: compiled once
add_library(canyon_fuzz_replay_main OBJECT replay_main.cpp)
target_link_libraries(canyon_fuzz_replay_main PRIVATE canyon::canyon canyon_dev_flags canyon_test_flags)

foreach(t ${CANYON_FUZZ_TARGETS})
  if(t STREQUAL "config" AND NOT nlohmann_json_FOUND)
    message(STATUS "canyon fuzz: nlohmann-json not found, no config target")
    continue()
  endif()
  add_executable(fuzz_replay_${t} fuzz_${t}.cpp $<TARGET_OBJECTS:canyon_fuzz_replay_main>)
  target_link_libraries(fuzz_replay_${t} PRIVATE canyon::canyon canyon_dev_flags canyon_test_flags)
  if(t STREQUAL "config")
    target_link_libraries(fuzz_replay_${t} PRIVATE nlohmann_json::nlohmann_json)
  endif()
  add_test(NAME fuzz_replay.${t}
           COMMAND fuzz_replay_${t} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}" "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t}")
  set_tests_properties(fuzz_replay.${t} PROPERTIES TIMEOUT 300)

  if(CANYON_BUILD_FUZZERS)
    add_executable(canyon_fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(canyon_fuzz_${t} PRIVATE canyon::canyon)
    target_compile_options(canyon_fuzz_${t} PRIVATE -g -fsanitize=fuzzer,address,undefined
                           -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_link_options(canyon_fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    if(t STREQUAL "config")
      target_link_libraries(canyon_fuzz_${t} PRIVATE nlohmann_json::nlohmann_json)
    endif()
  endif()
endforeach()
