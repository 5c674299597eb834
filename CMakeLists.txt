# ikd: analytic two-bone inverse kinematics as a gRPC service.
cmake_minimum_required(VERSION 3.25)
project(ikd VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(IK_BUILD_TESTS "Build the test suite" ON)
option(IK_BUILD_BENCHMARKS "Build the benchmarks (bench/)" ON)

# Every dependency comes from Debian packages (see scripts/setup.sh).
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

if(IK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()

# A unit test beside the code it tests: ik_test(NAME SOURCES... LIBS ...).
function(ik_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "IK_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()

include_directories(${PROJECT_SOURCE_DIR})

add_subdirectory(proto)
add_subdirectory(solver)
add_subdirectory(server)
add_subdirectory(client)
if(IK_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(IK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
