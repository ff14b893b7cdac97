# Writes OUTPUT, a C++ file defining FUNCTION (a qualified name, declared in HEADER) that returns
# INPUT's content as a std::string_view. Defaults: the station config's embedded default.
if(NOT FUNCTION)
  set(FUNCTION uavloc::config::embedded_default_text)
  set(HEADER uavloc/runtime/config.hpp)
endif()
file(READ ${INPUT} content)
set(delim "uavloc_txt")
string(REGEX MATCH "^(.*)::([^:]+)$" _ ${FUNCTION})
set(ns ${CMAKE_MATCH_1})
set(fn ${CMAKE_MATCH_2})
file(WRITE ${OUTPUT} "// Generated from ${INPUT}; do not edit.\n#include \"${HEADER}\"\n"
  "namespace ${ns} {\nstd::string_view ${fn}() {\n"
  "  static constexpr char text[] = R\"${delim}(${content})${delim}\";\n  return {text, sizeof text - 1};\n}\n}  // namespace ${ns}\n")
