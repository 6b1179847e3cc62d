# SPDX-License-Identifier: MIT
# canyon's components: INTERFACE targets canyon::<name> over the one include/ tree, each linking the
# components and packages its headers need. The same table drives the installed package config, so
# find_package(canyon COMPONENTS ...) finds exactly the packages of the components asked for.

# Every component canyon can define, in dependency order. A build defines those whose packages it
# found (engine and above need CHOLMOD and Threads; methods_json needs nlohmann_json; io_compressed
# needs zlib and liblzma).
set(CANYON_KNOWN_COMPONENTS gnss pdr io io_compressed sim engine factors methods methods_json canyon)

# canyon_component(<name> [COMPONENTS <components>...] [PACKAGES <find_package arguments>...]
#                  [LINK <targets>...])
# Defines canyon::<name> (the aggregate `canyon` keeps its target name canyon). COMPONENTS must be
# defined already; PACKAGES are what the package config passes to find_dependency, one quoted
# argument list per package; LINK are those packages' targets.
function(canyon_component name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "COMPONENTS;PACKAGES;LINK")
  if(NOT name IN_LIST CANYON_KNOWN_COMPONENTS)
    message(FATAL_ERROR "canyon_component(${name}): not in CANYON_KNOWN_COMPONENTS (${CANYON_KNOWN_COMPONENTS})")
  endif()
  set(target canyon_${name})
  if(name STREQUAL "canyon")
    set(target canyon)
  endif()
  add_library(${target} INTERFACE)
  add_library(canyon::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_compile_features(${target} INTERFACE cxx_std_17)
  target_include_directories(${target} INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  foreach(dep IN LISTS arg_COMPONENTS)
    if(NOT TARGET canyon::${dep})
      message(FATAL_ERROR "canyon_component(${name}): component ${dep} must be defined before it")
    endif()
    target_link_libraries(${target} INTERFACE canyon::${dep})
  endforeach()
  target_link_libraries(${target} INTERFACE ${arg_LINK})

  set(packages "")
  foreach(pkg IN LISTS arg_PACKAGES)
    string(APPEND packages " \"${pkg}\"")
  endforeach()
  set_property(GLOBAL APPEND PROPERTY CANYON_COMPONENTS ${name})
  set_property(GLOBAL APPEND_STRING PROPERTY CANYON_COMPONENT_TABLE
    "set(_canyon_needs_${name} ${arg_COMPONENTS})\nset(_canyon_packages_${name}${packages})\n")
endfunction()

# canyon_install_components(DESTINATION <dir>): installs every defined component with its own
# export file canyon-<name>-targets.cmake, and sets CANYON_BUILT_COMPONENTS and
# CANYON_COMPONENT_TABLE for canyonConfig.cmake.in.
function(canyon_install_components)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "DESTINATION" "")
  get_property(components GLOBAL PROPERTY CANYON_COMPONENTS)
  foreach(name IN LISTS components)
    get_target_property(target canyon::${name} ALIASED_TARGET)
    install(TARGETS ${target} EXPORT canyon-${name}-targets)
    install(EXPORT canyon-${name}-targets NAMESPACE canyon:: FILE canyon-${name}-targets.cmake
            DESTINATION ${arg_DESTINATION})
  endforeach()
  get_property(table GLOBAL PROPERTY CANYON_COMPONENT_TABLE)
  set(CANYON_BUILT_COMPONENTS "${components}" PARENT_SCOPE)
  set(CANYON_COMPONENT_TABLE "${table}" PARENT_SCOPE)
endfunction()
