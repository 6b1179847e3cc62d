# SPDX-License-Identifier: MIT
# FindCHOLMOD: locates SuiteSparse's CHOLMOD and the libraries it links against.
#
# Where SuiteSparse (>= 7) installs a CMake package configuration (CHOLMODConfig.cmake) it is used
# first, and must report a version; otherwise (Debian's SuiteSparse 5 ships none) canyon looks for
# the headers and libraries itself.
#
# Input:  CHOLMOD_USE_STATIC_LIBS (ON: prefer the static libraries, lib*.a).
# Result: imported target CHOLMOD::CHOLMOD, variables CHOLMOD_FOUND, CHOLMOD_INCLUDE_DIR,
#         CHOLMOD_LIBRARIES, CHOLMOD_VERSION. The target carries every entry of CHOLMOD_LIBRARIES:
#         cholmod, then what it calls (ccolamd, camd, colamd, amd, metis, LAPACK, BLAS, where
#         present), suitesparseconfig, libm and, for a static libcholmod, the OpenMP runtime:
#         the order a static link needs.
include(FindPackageHandleStandardArgs)

if(TARGET CHOLMOD::CHOLMOD)
  # Already found in this directory scope (a second find_package, e.g. from canyon's package config).
  set(CHOLMOD_FOUND TRUE)
  return()
endif()

# ---- SuiteSparse >= 7: its own package configuration ----
find_package(CHOLMOD CONFIG QUIET)
if(CHOLMOD_CONFIG)
  set(_cholmod_target "")
  if(CHOLMOD_USE_STATIC_LIBS AND TARGET SuiteSparse::CHOLMOD_static)
    set(_cholmod_target SuiteSparse::CHOLMOD_static)
  elseif(TARGET SuiteSparse::CHOLMOD)
    set(_cholmod_target SuiteSparse::CHOLMOD)
  elseif(TARGET SuiteSparse::CHOLMOD_static)
    set(_cholmod_target SuiteSparse::CHOLMOD_static)
  endif()
  if(NOT _cholmod_target)
    message(FATAL_ERROR "FindCHOLMOD: ${CHOLMOD_CONFIG} defines neither SuiteSparse::CHOLMOD nor "
                        "SuiteSparse::CHOLMOD_static; set CHOLMOD_DIR to another SuiteSparse installation")
  endif()
  if(NOT CHOLMOD_VERSION)
    message(FATAL_ERROR "FindCHOLMOD: ${CHOLMOD_CONFIG} reports no version (no CHOLMODConfigVersion.cmake); "
                        "canyon needs it to check compatibility: set CHOLMOD_DIR to a complete installation")
  endif()
  get_target_property(CHOLMOD_INCLUDE_DIR ${_cholmod_target} INTERFACE_INCLUDE_DIRECTORIES)
  set(CHOLMOD_LIBRARIES ${_cholmod_target})
  find_package_handle_standard_args(CHOLMOD REQUIRED_VARS CHOLMOD_CONFIG CHOLMOD_LIBRARIES VERSION_VAR CHOLMOD_VERSION)
  if(CHOLMOD_FOUND)
    add_library(CHOLMOD::CHOLMOD INTERFACE IMPORTED)
    set_target_properties(CHOLMOD::CHOLMOD PROPERTIES INTERFACE_LINK_LIBRARIES "${CHOLMOD_LIBRARIES}")
  endif()
  return()
endif()

# ---- headers and libraries found one by one ----
if(CHOLMOD_USE_STATIC_LIBS)
  set(_cholmod_suffixes "${CMAKE_FIND_LIBRARY_SUFFIXES}")
  set(CMAKE_FIND_LIBRARY_SUFFIXES .a)
endif()
find_path(CHOLMOD_INCLUDE_DIR NAMES cholmod.h PATH_SUFFIXES suitesparse ufsparse)
find_library(CHOLMOD_LIBRARY NAMES cholmod)
find_library(CHOLMOD_SUITESPARSECONFIG_LIBRARY NAMES suitesparseconfig)
find_library(CHOLMOD_AMD_LIBRARY NAMES amd)
find_library(CHOLMOD_COLAMD_LIBRARY NAMES colamd)
find_library(CHOLMOD_CAMD_LIBRARY NAMES camd)
find_library(CHOLMOD_CCOLAMD_LIBRARY NAMES ccolamd)
if(CHOLMOD_USE_STATIC_LIBS)
  set(CMAKE_FIND_LIBRARY_SUFFIXES "${_cholmod_suffixes}")
endif()
# What CHOLMOD itself calls, found as the system provides it (shared where it can): METIS is
# optional in CHOLMOD and some distributions ship only its versioned shared object.
find_library(CHOLMOD_METIS_LIBRARY NAMES metis libmetis.so.5)
find_library(CHOLMOD_LAPACK_LIBRARY NAMES lapack openblas)
find_library(CHOLMOD_BLAS_LIBRARY NAMES blas openblas)
find_library(CHOLMOD_M_LIBRARY NAMES m)  # libm: the static SuiteSparse libraries call sqrt etc.
# A static libcholmod built with OpenMP (Debian's is) needs the OpenMP runtime at link time: its
# libraries only, not -fopenmp, which would turn on OpenMP in the user's own code.
set(_cholmod_openmp "")
if(CHOLMOD_LIBRARY MATCHES "\\.a$")
  get_property(_cholmod_languages GLOBAL PROPERTY ENABLED_LANGUAGES)
  list(FILTER _cholmod_languages INCLUDE REGEX "^(C|CXX)$")
  if(_cholmod_languages)
    find_package(OpenMP QUIET COMPONENTS ${_cholmod_languages})
    list(GET _cholmod_languages 0 _cholmod_lang)
    set(_cholmod_openmp ${OpenMP_${_cholmod_lang}_LIBRARIES})
  endif()
endif()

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
                CHOLMOD_AMD_LIBRARY CHOLMOD_COLAMD_LIBRARY CHOLMOD_VERSION
  VERSION_VAR CHOLMOD_VERSION)

if(CHOLMOD_FOUND)
  set(CHOLMOD_LIBRARIES ${CHOLMOD_LIBRARY})
  foreach(_dep CCOLAMD CAMD COLAMD AMD METIS LAPACK BLAS SUITESPARSECONFIG M)
    if(CHOLMOD_${_dep}_LIBRARY)
      list(APPEND CHOLMOD_LIBRARIES ${CHOLMOD_${_dep}_LIBRARY})
    endif()
  endforeach()
  list(APPEND CHOLMOD_LIBRARIES ${_cholmod_openmp})
  list(REMOVE_DUPLICATES CHOLMOD_LIBRARIES)  # openblas may serve as both LAPACK and BLAS
  list(SUBLIST CHOLMOD_LIBRARIES 1 -1 _cholmod_deps)
  add_library(CHOLMOD::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${_cholmod_deps}")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY CHOLMOD_SUITESPARSECONFIG_LIBRARY CHOLMOD_AMD_LIBRARY
                 CHOLMOD_COLAMD_LIBRARY CHOLMOD_CAMD_LIBRARY CHOLMOD_CCOLAMD_LIBRARY CHOLMOD_METIS_LIBRARY
                 CHOLMOD_LAPACK_LIBRARY CHOLMOD_BLAS_LIBRARY CHOLMOD_M_LIBRARY)
