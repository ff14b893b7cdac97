# Writes OUTPUT, a C++ file defining uavloc::config::embedded_default_text() as INPUT's content.
file(READ ${INPUT} content)
set(delim "uavloc_cfg")
file(WRITE ${OUTPUT} "// Generated from ${INPUT}; do not edit.\n#include \"uavloc/runtime/config.hpp\"\n"
  "namespace uavloc::config {\nstd::string_view embedded_default_text() {\n"
  "  static constexpr char text[] = R\"${delim}(${content})${delim}\";\n  return {text, sizeof text - 1};\n}\n}  // namespace uavloc::config\n")
