# gateway_uwb: DWM1001 UWB tag (binary TLV API, PANS shell streaming, plain lines) -> RangeSample.
# uavloc_uwb is the pure logic (line assembly, parsers, shell session, serial device, reconnects,
# address mapping) with no DDS in it; uavloc-gateway-uwb wires it to DDS.
add_library(uavloc_uwb STATIC
  src/device_link.cpp
  src/epoch_clock.cpp
  src/line_assembler.cpp
  src/parsers.cpp
  src/range_mapper.cpp
  src/rate_limiter.cpp
  src/serial_port.cpp
  src/session.cpp
  src/tlv.cpp)
target_include_directories(uavloc_uwb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Only the header-only Clock of the runtime is used; the runtime library (DDS) is not linked.
target_include_directories(uavloc_uwb PUBLIC ${PROJECT_SOURCE_DIR}/services/include)
target_link_libraries(uavloc_uwb PUBLIC spdlog::spdlog Threads::Threads)

add_executable(uavloc-gateway-uwb main.cpp)
target_link_libraries(uavloc-gateway-uwb PRIVATE uavloc_uwb uavloc_runtime)
set_target_properties(uavloc-gateway-uwb PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
