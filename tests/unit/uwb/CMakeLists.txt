# gateway_uwb: parsers, line assembly, the shell session against the simulated tag over a real pty,
# and the gateway executable against the simulated tag over DDS.

uavloc_unit_test(NAME test_uwb
  SOURCES
    test_line_assembler.cpp
    test_parsers.cpp
    test_tlv.cpp
    test_tlv_session.cpp
    test_epoch_clock.cpp
    test_random_stream.cpp
    test_support.cpp
    test_shell_tag.cpp
    test_shell_session.cpp
    test_gateway_process.cpp
  LIBS uavloc_uwb uavloc_runtime uavloc_field_sim)
target_compile_definitions(test_uwb PRIVATE
  UAVLOC_GATEWAY_UWB_EXE="$<TARGET_FILE:uavloc-gateway-uwb>")
add_dependencies(test_uwb uavloc-gateway-uwb)
