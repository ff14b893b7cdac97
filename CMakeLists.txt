cmake_minimum_required(VERSION 3.22)
project(uavloc VERSION 0.1.0 LANGUAGES C CXX)

# uavloc: localizing ground devices with a drone over Cyclone DDS.
# Layout (fixed): idl/ services/ gateway_uwb/ gateway_mavlink/ localizer_service/ dashboard_cli/
# tests/ deploy/. Every folder is one library of pure logic plus thin executables.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(UAVLOC_WERROR "Treat warnings as errors (CI)" OFF)
add_compile_options(-Wall -Wextra)
if(UAVLOC_WERROR)
  add_compile_options(-Werror)
endif()

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GeographicLib REQUIRED)
find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(Threads REQUIRED)

enable_testing()

add_subdirectory(idl)
add_subdirectory(services)
add_subdirectory(gateway_uwb)
add_subdirectory(gateway_mavlink)
add_subdirectory(localizer_service)
add_subdirectory(dashboard_cli)
add_subdirectory(tests)
