# SPDX-License-Identifier: MIT
# FindCHOLMOD: locates SuiteSparse's CHOLMOD and the libraries it links against.
#
# Debian's SuiteSparse 5 ships no CMake package configuration, so canyon looks for the
# headers and libraries itself. Where a SuiteSparse >= 7 config exists it is used first.
#
# Result: imported target CHOLMOD::CHOLMOD, variables CHOLMOD_FOUND, CHOLMOD_INCLUDE_DIR,
# CHOLMOD_LIBRARIES, CHOLMOD_VERSION.
include(FindPackageHandleStandardArgs)

if(NOT TARGET CHOLMOD::CHOLMOD)
  find_package(CHOLMOD CONFIG QUIET NO_MODULE)
  if(TARGET SuiteSparse::CHOLMOD)
    add_library(CHOLMOD::CHOLMOD INTERFACE IMPORTED)
    set_target_properties(CHOLMOD::CHOLMOD PROPERTIES INTERFACE_LINK_LIBRARIES SuiteSparse::CHOLMOD)
    set(CHOLMOD_FOUND TRUE)
    return()
  endif()
endif()

find_path(CHOLMOD_INCLUDE_DIR NAMES cholmod.h PATH_SUFFIXES suitesparse ufsparse)
find_library(CHOLMOD_LIBRARY NAMES cholmod)
find_library(CHOLMOD_SUITESPARSECONFIG_LIBRARY NAMES suitesparseconfig)
find_library(CHOLMOD_AMD_LIBRARY NAMES amd)
find_library(CHOLMOD_COLAMD_LIBRARY NAMES colamd)
find_library(CHOLMOD_CAMD_LIBRARY NAMES camd)
find_library(CHOLMOD_CCOLAMD_LIBRARY NAMES ccolamd)

if(CHOLMOD_INCLUDE_DIR AND EXISTS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h")
  set(_cholmod_h "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h")
elseif(CHOLMOD_INCLUDE_DIR)
  set(_cholmod_h "${CHOLMOD_INCLUDE_DIR}/cholmod.h")
endif()
if(_cholmod_h)
  file(STRINGS "${_cholmod_h}" _main REGEX "^#define CHOLMOD_MAIN_VERSION +[0-9]+")
  file(STRINGS "${_cholmod_h}" _sub REGEX "^#define CHOLMOD_SUB_VERSION +[0-9]+")
  string(REGEX MATCH "[0-9]+$" _main "${_main}")
  string(REGEX MATCH "[0-9]+$" _sub "${_sub}")
  if(_main)
    set(CHOLMOD_VERSION "${_main}.${_sub}")
  endif()
endif()

find_package_handle_standard_args(CHOLMOD
  REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR CHOLMOD_SUITESPARSECONFIG_LIBRARY
                CHOLMOD_AMD_LIBRARY CHOLMOD_COLAMD_LIBRARY
  VERSION_VAR CHOLMOD_VERSION)

if(CHOLMOD_FOUND)
  set(CHOLMOD_LIBRARIES ${CHOLMOD_LIBRARY} ${CHOLMOD_AMD_LIBRARY} ${CHOLMOD_COLAMD_LIBRARY}
      ${CHOLMOD_SUITESPARSECONFIG_LIBRARY})
  foreach(_opt CAMD CCOLAMD)
    if(CHOLMOD_${_opt}_LIBRARY)
      list(APPEND CHOLMOD_LIBRARIES ${CHOLMOD_${_opt}_LIBRARY})
    endif()
  endforeach()
  if(NOT TARGET CHOLMOD::CHOLMOD)
    add_library(CHOLMOD::CHOLMOD UNKNOWN IMPORTED)
    set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
      IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${CHOLMOD_AMD_LIBRARY};${CHOLMOD_COLAMD_LIBRARY};${CHOLMOD_SUITESPARSECONFIG_LIBRARY}")
  endif()
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY CHOLMOD_SUITESPARSECONFIG_LIBRARY
                 CHOLMOD_AMD_LIBRARY CHOLMOD_COLAMD_LIBRARY CHOLMOD_CAMD_LIBRARY CHOLMOD_CCOLAMD_LIBRARY)
