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

# Compiler cache: every configuration (scripts, presets, the image's build
# stage) compiles through ccache when it is installed. Paths are rewritten
# relative to the source tree and the working directory is not hashed, so a
# fresh clone in another folder (as CI makes) hits the same cache entries.
option(IK_CCACHE "Compile through ccache when it is installed" ON)
find_program(IK_CCACHE_PROGRAM ccache)
if(IK_CCACHE AND IK_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
      CCACHE_NOHASHDIR=1 CCACHE_SLOPPINESS=pch_defines,time_macros
      ${IK_CCACHE_PROGRAM})
endif()

option(IK_BUILD_TESTS "Build the test suite" ON)
option(IK_BUILD_BENCHMARKS "Build the benchmarks (bench/)" ON)

# Every dependency comes from Debian packages (see scripts/setup.sh).
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
# Boost.Beast and Asio (libboost-dev, header-only): the event-driven HTTP
# server of the gateway and /metrics (server/transport/http_server.h), linked
# by ik_transport only. prometheus-cpp is used for its core (registry, text
# format) only.
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# absl::Status / StatusOr: errors off the RPC path in server/, client/ and
# verify/ (docs/architecture.md).
find_package(absl CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

# Warnings on the project's own targets (ik_project_warnings below), errors
# with IK_WERROR: the presets and scripts turn it on; a distribution build of
# the sources keeps it off, since a newer compiler may add warnings.
option(IK_WERROR "Treat warnings as errors on the project's own targets" OFF)
# Beyond -Wall -Wextra, the part of Abseil's GCC warning set that this code
# keeps clean. Left out: -Woverloaded-virtual (gRPC's generated callback
# services hide the synchronous overloads by design) and the -Wconversion
# family (every size_t/int and double/float meeting would need a cast).
set(IK_WARNING_FLAGS -Wall -Wextra -Wno-unused-parameter -Wshadow -Wcast-qual
    -Wextra-semi -Wformat=2 -Wnon-virtual-dtor -Wpointer-arith -Wvla)
if(IK_WERROR)
  list(APPEND IK_WARNING_FLAGS -Werror)
endif()

# --- Sanitizers and fuzzing ---------------------------------------------------
# Whole-build instrumentation, so every library, test and the ikd/ik children
# the tests fork are checked alike. scripts/test.sh builds each configuration
# in its own directory; README "Fuzzing and sanitizers" says how to run them.
set(IK_SANITIZE "" CACHE STRING
    "Instrument every target: address (ASan + UBSan), thread (TSan) or empty")
set_property(CACHE IK_SANITIZE PROPERTY STRINGS "" address thread)
option(IK_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(IK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IK_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  if(NOT IK_BUILD_TESTS)
    message(FATAL_ERROR "IK_FUZZ needs IK_BUILD_TESTS (tests/fuzz lives there)")
  endif()
  # The fuzzers' invariant checks catch wrong answers; ASan and UBSan catch
  # the memory errors and UB that would otherwise pass silently.
  if(IK_SANITIZE STREQUAL "thread")
    message(FATAL_ERROR "IK_FUZZ builds with IK_SANITIZE=address, not thread")
  endif()
  set(IK_SANITIZE address)
  # Coverage feedback in every library; libFuzzer's main only in the fuzzers.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(IK_SANITIZE STREQUAL "address")
  # No UB recovery: a UBSan report must fail the test, not scroll by.
  # _GLIBCXX_ASSERTIONS adds bounds checks to std containers; it keeps the ABI.
  add_compile_options(-fsanitize=address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12's sanitizer instrumentation makes -Wmaybe-uninitialized fire
    # falsely inside libstdc++ (<regex>, std::function).
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
elseif(IK_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT IK_SANITIZE STREQUAL "")
  message(FATAL_ERROR "IK_SANITIZE must be address, thread or empty, "
                      "got '${IK_SANITIZE}'")
endif()

# ik_label_tests(LABEL TARGETS...) gives every test that gtest_discover_tests
# found in each of TARGETS the CTest label LABEL (ctest -L LABEL), and makes
# the target ik_LABEL_tests build them all, so a build of just those tests
# (scripts/test.sh's TSan phase) cannot miss one. Discovery names the tests
# only at ctest time, so the label is set by a script CTest includes after
# the target's discovered-test list.
function(ik_label_tests label)
  if(NOT TARGET ik_${label}_tests)
    add_custom_target(ik_${label}_tests)
  endif()
  add_dependencies(ik_${label}_tests ${ARGN})
  foreach(target ${ARGN})
    get_target_property(dir ${target} SOURCE_DIR)
    set(script "${CMAKE_CURRENT_BINARY_DIR}/${target}_label_${label}.cmake")
    string(CONFIGURE [=[
if(NOT DEFINED @target@_TESTS)  # not built: label the failing placeholder
  set_tests_properties(@target@_NOT_BUILT PROPERTIES LABELS @label@)
elseif(@target@_TESTS)
  set_tests_properties(${@target@_TESTS} PROPERTIES LABELS @label@)
endif()
]=] content @ONLY)
    file(WRITE "${script}" "${content}")
    set_property(DIRECTORY "${dir}" APPEND PROPERTY TEST_INCLUDE_FILES
                 "${script}")
  endforeach()
endfunction()
# --- end of sanitizers and fuzzing --------------------------------------------

if(IK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()

# A GoogleTest binary beside the code it tests:
#   ik_test(NAME SOURCES... LIBS... [LABELS label...] [RUN_SERIAL])
# LABELS go on every test discovered in it (ik_label_tests); RUN_SERIAL for
# tests that judge a whole process's throughput, memory or timing.
function(ik_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main)
  # Tests include what they test by its project-rooted path.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  set(properties ENVIRONMENT "IK_BINARY_DIR=${PROJECT_BINARY_DIR}")
  if(ARG_RUN_SERIAL)
    list(APPEND properties RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  foreach(label ${ARG_LABELS})
    ik_label_tests(${label} ${name})
  endforeach()
endfunction()

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(solver)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(verify)
add_subdirectory(verify_suite)
# cmake --install and cpack (the Debian packages); docs/install.md.
add_subdirectory(packaging)
if(IK_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(IK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# ik_project_warnings(DIR): IK_WARNING_FLAGS on every target built in DIR and
# below, except generated code (targets with the IK_GENERATED_CODE property,
# see ik_proto_library). Walking the tree, rather than a call per target,
# means a new target cannot be left out.
function(ik_project_warnings dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    get_target_property(generated ${target} IK_GENERATED_CODE)
    if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|OBJECT_LIBRARY)$"
       AND NOT generated)
      target_compile_options(${target} PRIVATE ${IK_WARNING_FLAGS})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(subdir ${subdirs})
    ik_project_warnings(${subdir})
  endforeach()
endfunction()
ik_project_warnings(${PROJECT_SOURCE_DIR})
