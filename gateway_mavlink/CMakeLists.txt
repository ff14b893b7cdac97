# MAVLink C headers, generated at build time by pymavlink's mavgen from the XML it ships
# (pymavlink's version is pinned in deploy/uavloc). Consumers get them as SYSTEM includes: the
# generated code is not ours to warn about.
set(MAVLINK_DIALECT common)
set(MAVLINK_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/mavlink)
add_custom_command(
  OUTPUT ${MAVLINK_GEN_DIR}/${MAVLINK_DIALECT}/mavlink.h
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${MAVLINK_GEN_DIR}
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/mavgen.py ${MAVLINK_GEN_DIR} ${MAVLINK_DIALECT}
  DEPENDS ${PROJECT_SOURCE_DIR}/cmake/mavgen.py
  COMMENT "Generating MAVLink C library (${MAVLINK_DIALECT}) with pymavlink mavgen")
add_custom_target(mavlink_generate DEPENDS ${MAVLINK_GEN_DIR}/${MAVLINK_DIALECT}/mavlink.h)
add_library(mavlink_c INTERFACE)
add_dependencies(mavlink_c mavlink_generate)
target_include_directories(mavlink_c SYSTEM INTERFACE ${MAVLINK_GEN_DIR})

# Pure logic: URLs, frame decoding, geodesy, time mapping, pose tracking, the ground station. No DDS.
add_library(uavloc_mavlink STATIC
  src/url.cpp
  src/decoder.cpp
  src/signing.cpp
  src/geodesy.cpp
  src/time_map.cpp
  src/pose_tracker.cpp
  src/ground_station.cpp
  src/udp.cpp
  src/transport.cpp)
target_include_directories(uavloc_mavlink PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavloc_mavlink PUBLIC mavlink_c ${GeographicLib_LIBRARIES} Eigen3::Eigen PRIVATE spdlog::spdlog)
target_include_directories(uavloc_mavlink SYSTEM PUBLIC ${GeographicLib_INCLUDE_DIRS})
target_include_directories(uavloc_mavlink PUBLIC ${PROJECT_SOURCE_DIR}/services/include)
# mavlink_helpers.h takes addresses of packed members; harmless on x86/ARM with GCC.
target_compile_options(uavloc_mavlink PUBLIC -Wno-address-of-packed-member)

add_executable(uavloc-gateway-mavlink main.cpp)
target_link_libraries(uavloc-gateway-mavlink PRIVATE uavloc_mavlink uavloc_runtime)
set_target_properties(uavloc-gateway-mavlink PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
