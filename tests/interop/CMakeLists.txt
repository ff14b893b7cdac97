# Interop tests: our executables against reference implementations of the other end of a wire.
foreach(module mavlink)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
