# The shared service runtime: DDS RAII wrappers, QoS profiles, topics, run loop, health, config.
set(UAVLOC_DEFAULT_CONFIG ${PROJECT_SOURCE_DIR}/deploy/config/paper-testbed.pbtxt)
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp)
add_custom_command(
  OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${UAVLOC_DEFAULT_CONFIG} -DOUTPUT=${_embedded}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${UAVLOC_DEFAULT_CONFIG} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the default station config")

set(_access_table ${CMAKE_CURRENT_BINARY_DIR}/embedded_access_table.cpp)
add_custom_command(
  OUTPUT ${_access_table}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/deploy/security/access.table -DOUTPUT=${_access_table}
          -DFUNCTION=uavloc::access::embedded_table_text -DHEADER=uavloc/runtime/access.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/deploy/security/access.table ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the access table")

add_library(uavloc_runtime STATIC
  runtime/access.cpp
  runtime/admission.cpp
  runtime/config.cpp
  runtime/dds_status.cpp
  runtime/service.cpp
  ${_embedded}
  ${_access_table})
target_include_directories(uavloc_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavloc_runtime
  PUBLIC uavloc_msgs uavloc_proto CycloneDDS::ddsc spdlog::spdlog CLI11::CLI11 Threads::Threads)

add_subdirectory(field_sim)
add_subdirectory(planner)
add_subdirectory(survey)
add_subdirectory(health_check)
add_subdirectory(recorder)
add_subdirectory(replay)
