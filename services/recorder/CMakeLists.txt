# Recording (.uavlog): uavloc_recording is the format (writer, reader, summary) over the protobuf
# schema idl/recording.proto, with no DDS; uavloc_recording_samples converts the IDL structs to
# and from their protobuf mirrors (used by uavloc-recorder here and uavloc-replay in ../replay).
add_library(uavloc_recording STATIC src/format.cpp src/summary.cpp)
target_include_directories(uavloc_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavloc_recording PUBLIC uavloc_proto)

add_library(uavloc_recording_samples STATIC src/samples.cpp)
target_link_libraries(uavloc_recording_samples PUBLIC uavloc_recording uavloc_msgs uavloc_runtime)

add_executable(uavloc-recorder main.cpp)
target_link_libraries(uavloc-recorder PRIVATE uavloc_recording_samples uavloc_runtime)
target_compile_definitions(uavloc-recorder PRIVATE UAVLOC_VERSION="${PROJECT_VERSION}")
set_target_properties(uavloc-recorder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
