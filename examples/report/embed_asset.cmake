# SPDX-License-Identifier: MIT
# Turns one asset file into a C++ header holding its bytes as a raw string literal:
#   cmake -DASSET=<file> -DHEADER=<out.hpp> -DSYMBOL=<name> -P embed_asset.cmake
# The header declares `inline constexpr std::string_view canyon::report::assets::<SYMBOL>`, equal to the
# file byte for byte. A file containing the literal's closing delimiter is refused, so the text can
# never end the literal early.
foreach(_var ASSET HEADER SYMBOL)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "embed_asset.cmake: -D${_var}=... is required")
  endif()
endforeach()
file(READ "${ASSET}" _text)
set(_delim "canyon_asset")
string(FIND "${_text}" ")${_delim}\"" _clash)
if(NOT _clash EQUAL -1)
  message(FATAL_ERROR "${ASSET}: contains the sequence )${_delim}\" that would end the raw string")
endif()
get_filename_component(_name "${ASSET}" NAME)
set(_out "// Generated from ${_name} by embed_asset.cmake; edit the asset, not this file.\n")
string(APPEND _out "#pragma once\n#include <string_view>\nnamespace canyon::report::assets {\n")
string(APPEND _out "inline constexpr std::string_view ${SYMBOL} = R\"${_delim}(${_text})${_delim}\";\n")
string(APPEND _out "}  // namespace canyon::report::assets\n")
file(WRITE "${HEADER}" "${_out}")
