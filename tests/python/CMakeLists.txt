# SPDX-License-Identifier: MIT
# pytest over tests/python, one ctest entry per file (they run in parallel), with the module of the
# build tree (PYTHONPATH), the canyon tool and a C++ program building the same graph as the Python
# test (graph_reference.cpp) passed in environment variables.
if(TARGET canyon_python)
  add_executable(python_graph_reference graph_reference.cpp)
  target_link_libraries(python_graph_reference PRIVATE canyon::canyon canyon_dev_flags)
  canyon_decompress_data(_py_have_xz "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz")
  set(_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1" "CANYON_DATA_DIR=${CANYON_DATA_DIR}"
           "CANYON_GRAPH_REFERENCE=$<TARGET_FILE:python_graph_reference>")
  if(_py_have_xz)
    list(APPEND _env "CANYON_PIXEL5_OBS=${CANYON_TEST_XZ_DIR}/Pixel5_GnssLog.21o")
  endif()
  if(TARGET canyon_tool)
    list(APPEND _env "CANYON_TOOL=$<TARGET_FILE:canyon_tool>")
  endif()
  foreach(_case readers run errors graph smoothers tools)
    add_test(NAME python.${_case}
             COMMAND ${CANYON_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/test_${_case}.py)
    set_tests_properties(python.${_case} PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 900)
  endforeach()
  set_tests_properties(python.run PROPERTIES COST 200)
endif()
