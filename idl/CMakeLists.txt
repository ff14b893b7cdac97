# DDS topic types: generated once into one static library (STYLE 2). Debian's idlc_generate makes
# an INTERFACE library whose generated .c would otherwise compile into every consumer.
idlc_generate(TARGET uavloc_idl FILES uavloc.idl)
add_library(uavloc_msgs STATIC)
target_link_libraries(uavloc_msgs PRIVATE uavloc_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(uavloc_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(uavloc_msgs PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)

# Protobuf schemas: station config and the recording format (.uavlog).
add_library(uavloc_proto STATIC config.proto recording.proto)
protobuf_generate(TARGET uavloc_proto LANGUAGE cpp)
target_include_directories(uavloc_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(uavloc_proto PUBLIC protobuf::libprotobuf)
set_target_properties(uavloc_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code is not ours to warn about.
target_compile_options(uavloc_proto PRIVATE -Wno-unused-parameter -Wno-error)
