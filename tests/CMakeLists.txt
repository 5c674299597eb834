# Integration tests: real ikd servers on ephemeral loopback ports, real HTTP
# scrapes, real client processes.
# Labels (set where each test is declared): "concurrency" marks the
# multi-threaded tests (in-process servers, ikd and ik processes, the worker
# pool) that scripts/test.sh runs under TSan; "reliability" marks hostile
# HTTP input and connection abuse (slow, stalled and non-reading clients).
add_library(ik_test_support process_util.cc)
target_include_directories(ik_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_test_support PUBLIC Threads::Threads)

# Requests the gRPC and HTTP service tests share (service_requests.h) and the
# API's bad-input rows (bad_input_cases.h), one table that each of them sends
# through its own transport.
add_library(ik_request_test_support bad_input_cases.cc service_requests.cc
            largest_messages.cc)
target_include_directories(ik_request_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_request_test_support PUBLIC ik::proto)

# --- service (server/) tests -------------------------------------------------
ik_test(ik_service_test SOURCES ik_service_test.cc
        LIBS ik::ikd ik_request_test_support LABELS concurrency)
ik_test(ik_service_limits_test SOURCES ik_service_limits_test.cc
        LIBS ik::ikd ik_test_support ik_request_test_support
        LABELS concurrency)
ik_test(ik_service_3d_test SOURCES ik_service_3d_test.cc
        LIBS ik::ikd ik_request_test_support LABELS concurrency)
ik_test(ik_service_joints_test SOURCES ik_service_joints_test.cc
        LIBS ik::ikd ik_test_support ik_request_test_support
        LABELS concurrency)

# Reflection client stubs for tests only; this binary talks to an ikd process
# and links no server code, so its generated classes cannot clash with the
# ones inside libgrpc++_reflection.
ik_proto_library(ik_reflection_proto ${CMAKE_CURRENT_SOURCE_DIR}/protos
                 grpc/reflection/v1alpha/reflection.proto)
ik_test(reflection_test SOURCES reflection_test.cc
        LIBS ik_reflection_proto ik::proto ik_test_support LABELS concurrency)
ik_test(metrics_test SOURCES metrics_test.cc LIBS ik::proto ik_test_support
        LABELS concurrency)
ik_test(ikd_process_test SOURCES ikd_process_test.cc
        LIBS ik::proto ik_test_support LABELS concurrency)
add_dependencies(reflection_test ikd)
add_dependencies(metrics_test ikd)
add_dependencies(ikd_process_test ikd)
# The HTTP/JSON gateway and the playground's files, in process and through
# the ikd binary (server/gateway/http_gateway.h).
ik_test(http_gateway_test SOURCES http_gateway_test.cc
        LIBS ik::ikd ik_test_support ik_request_test_support
             nlohmann_json::nlohmann_json
        LABELS concurrency)
target_compile_definitions(http_gateway_test
  PRIVATE IK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IK_THREE_DIR="${IK_THREE_DIR}")
add_dependencies(http_gateway_test ikd)
# Every batch method and option at exactly --max-batch and one over, over
# gRPC and the HTTP gateway of an in-process server. Not labelled
# concurrency: its threads are the ones ik_service_test and
# http_gateway_test run under TSan, and its 41 batches of 20,000 targets
# would add minutes there.
ik_test(batch_limits_test SOURCES batch_limits_test.cc
        LIBS ik::ikd ik_test_support ik_request_test_support
             nlohmann_json::nlohmann_json)
# Malformed HTTP requests, sent raw to an in-process gateway.
ik_test(http_wire_input_test SOURCES http_wire_input_test.cc
        LIBS ik::ikd ik_test_support LABELS reliability)
# --- client (client/) tests --------------------------------------------------
# The `ik` binary as a child process against a live ikd, plus library checks;
# client_fixture.h is their shared fixture (a live ikd, `ik` runs, direct
# calls).
add_library(ik_client_test_support client_fixture.cc)
target_link_libraries(ik_client_test_support
  PUBLIC ik_test_support ik::proto gRPC::grpc++ GTest::gtest
  PRIVATE ik_hardening_test_support)
ik_test(ik_client_test SOURCES ik_client_test.cc
        LIBS ik_client_test_support ik::client nlohmann_json::nlohmann_json
        LABELS concurrency)
ik_test(ik_client_limits_test SOURCES ik_client_limits_test.cc
        LIBS ik_client_test_support ik::client nlohmann_json::nlohmann_json)
ik_test(ik_client_3d_test SOURCES ik_client_3d_test.cc
        LIBS ik_client_test_support ik::client nlohmann_json::nlohmann_json)
ik_test(ik_client_joints_test SOURCES ik_client_joints_test.cc
        LIBS ik_client_test_support ik::client nlohmann_json::nlohmann_json)
foreach(name ik_client_test ik_client_limits_test ik_client_3d_test
        ik_client_joints_test)
  add_dependencies(${name} ik ikd)
endforeach()
# --- hardening tests: limits, keepalive, TLS, shutdown, load -----------------
# Real ikd (and ik) processes; answers are checked against the solver linked
# into the tests. make_test_certs.sh makes the throwaway TLS certificates.
add_library(ik_hardening_test_support hardening_util.cc)
target_link_libraries(ik_hardening_test_support
  PUBLIC ik_test_support ik::ikd GTest::gtest)
target_compile_definitions(ik_hardening_test_support
  PRIVATE IK_CERT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/make_test_certs.sh")
foreach(name limits_test keepalive_test tls_test)
  ik_test(${name} SOURCES ${name}.cc LIBS ik_hardening_test_support)
  add_dependencies(${name} ikd ik)
endforeach()
# The flood of limits_test sends the largest method's batches
# (SpreadSolveJointsBatch).
target_link_libraries(limits_test PRIVATE ik_request_test_support)
ik_test(wire_input_test SOURCES wire_input_test.cc
        LIBS ik_hardening_test_support LABELS concurrency)
add_dependencies(wire_input_test ikd ik)
# These measure a whole ikd's throughput, memory and shutdown timing, so they
# run alone (RUN_SERIAL) rather than beside other tests on shared cores.
foreach(name shutdown_test load_test)
  ik_test(${name} SOURCES ${name}.cc LIBS ik_hardening_test_support RUN_SERIAL)
  add_dependencies(${name} ikd ik)
endforeach()
# Hundreds of stalled, trickling and non-reading connections on every port
# of one ikd: too heavy for the sanitizer phases, so plain builds only.
if(IK_SANITIZE STREQUAL "" AND NOT IK_FUZZ)
  ik_test(slow_client_test SOURCES slow_client_test.cc
          LIBS ik_hardening_test_support LABELS reliability RUN_SERIAL)
  add_dependencies(slow_client_test ikd)
endif()
# --- end of hardening tests --------------------------------------------------
# --- verification (verify/, verify_suite/) tests -----------------------------
# ik-verify as a process against a real ikd, against tests/faulty_ikd (a
# deliberately wrong IkService), in process and with case files; and ikd's
# live shadow verification (--verify-sample).
add_executable(faulty_ikd faulty_ikd.cc)
target_link_libraries(faulty_ikd PRIVATE ik::service ik::proto ik::solver gRPC::grpc++)
ik_test(ik_verify_test SOURCES ik_verify_test.cc
        LIBS ik_test_support ik::proto nlohmann_json::nlohmann_json)
add_dependencies(ik_verify_test ik-verify faulty_ikd ikd)

# --- ecosystem tests: containers, dashboards, Prometheus, Python, LB ---------
# Python scripts (tests/ecosystem/*_test.py, Debian's /usr/bin/python3)
# against the built ikd and ik: docker/ and docker/k8s/ files validated
# offline (promtool, docker-compose config, ldd + dpkg for the image's
# runtime packages), the Grafana dashboard's metric names against a live
# scrape, a real Prometheus scraping a live ikd, the Python example client
# and reflection from Python, the proto's documentation and lint, and
# `ik --lb round_robin` over three ikd. Exit 77 = skipped (a tool that
# cannot be installed; the output says which). ctest -L ecosystem runs them.
set(IK_ECOSYSTEM_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ecosystem)
# ik_ecosystem_test(NAME SCRIPT [UNITTEST_CLASS...])
function(ik_ecosystem_test name script)
  add_test(NAME ecosystem.${name}
           COMMAND /usr/bin/python3 ${IK_ECOSYSTEM_DIR}/${script} ${ARGN})
  set_tests_properties(ecosystem.${name} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS ecosystem
    ENVIRONMENT "IK_SOURCE_DIR=${PROJECT_SOURCE_DIR};IK_IKD=$<TARGET_FILE:ikd>;IK_IK=$<TARGET_FILE:ik>;IK_VERIFY=$<$<TARGET_EXISTS:ik-verify>:$<TARGET_FILE:ik-verify>>;PYTHONDONTWRITEBYTECODE=1")
endfunction()
ik_ecosystem_test(proto_lint proto_lint_test.py)
ik_ecosystem_test(prometheus_config deploy_config_test.py PrometheusConfigTest)
ik_ecosystem_test(compose deploy_config_test.py ComposeTest)
ik_ecosystem_test(k8s_manifests deploy_config_test.py KubernetesTest)
ik_ecosystem_test(dockerfile dockerfile_test.py DockerfileStructureTest)
ik_ecosystem_test(dashboard dashboard_test.py)
ik_ecosystem_test(prometheus_scrape prometheus_test.py)
ik_ecosystem_test(python_client python_client_test.py)
ik_ecosystem_test(round_robin round_robin_test.py)
# --- end of ecosystem tests --------------------------------------------------

# --- container tests: the image built and run, compose replicas -------------
# ctest -L container. They build docker/Dockerfile (minutes) and start a
# Docker engine when none runs (tests/ecosystem/docker_engine.py), so they
# run alone, and only in the normal phase: the image holds its own Release
# build, which a sanitizer or fuzz configuration of this tree would not
# change. The compose test uses the image the image test built, and so does
# container_slow_clients: slow_client_test's own binary run against the image
# (run_against_image.py sets IK_IKD_IMAGE, and tests/process_util.h then
# starts each ikd as `docker run --network host` of it, so ikd sees the real
# 127.0.0.x source addresses the per-address caps are about).
if(IK_SANITIZE STREQUAL "" AND NOT IK_FUZZ)
  ik_ecosystem_test(container_image container_image_test.py)
  ik_ecosystem_test(container_compose container_compose_test.py)
  ik_ecosystem_test(container_slow_clients run_against_image.py
                    $<TARGET_FILE:slow_client_test>)
  set(IK_CONTAINER_TESTS ecosystem.container_image
      ecosystem.container_compose ecosystem.container_slow_clients)
  set_tests_properties(${IK_CONTAINER_TESTS}
    PROPERTIES LABELS "ecosystem;container" RUN_SERIAL TRUE TIMEOUT 2400)
  set_tests_properties(ecosystem.container_image PROPERTIES
    FIXTURES_SETUP ik_container_image)
  set_tests_properties(ecosystem.container_compose
    ecosystem.container_slow_clients PROPERTIES
    FIXTURES_REQUIRED ik_container_image TIMEOUT 900)
endif()

# --- install and package tests: cmake --install, the embed example, cpack ---
# tests/install/*_test.py (Debian's /usr/bin/python3): the build installed
# into a temporary prefix and examples/embed built against it (label
# install); the .deb installed into a fresh mmdebstrap bookworm and run there
# (label package, as root; minutes, mostly mmdebstrap and apt); the README's
# quick start and install commands on a plain bookworm (label package); one
# version everywhere (label install). They read the normal build, so they run
# in the normal phase only, not again under the sanitizers or the fuzzer.
if(IK_SANITIZE STREQUAL "" AND NOT IK_FUZZ)
  set(IK_INSTALL_TEST_ENV
      "IK_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "IK_BINARY_DIR=${PROJECT_BINARY_DIR}"
      "IK_PROJECT_VERSION=${PROJECT_VERSION}"
      "IK_CMAKE=${CMAKE_COMMAND}" "IK_CPACK=${CMAKE_CPACK_COMMAND}"
      "IK_IKD=$<TARGET_FILE:ikd>" "IK_IK=$<TARGET_FILE:ik>"
      "IK_VERIFY=$<TARGET_FILE:ik-verify>" "PYTHONDONTWRITEBYTECODE=1")
  # ik_install_test(NAME LABEL TIMEOUT_SECONDS SCRIPT [PROPERTY VALUE...])
  function(ik_install_test name label timeout script)
    add_test(NAME ${label}.${name}
             COMMAND /usr/bin/python3
                     ${CMAKE_CURRENT_SOURCE_DIR}/install/${script})
    set_tests_properties(${label}.${name} PROPERTIES
      SKIP_RETURN_CODE 77 TIMEOUT ${timeout} LABELS ${label}
      ENVIRONMENT "${IK_INSTALL_TEST_ENV}" ${ARGN})
  endfunction()
  ik_install_test(prefix install 300 install_test.py)
  ik_install_test(versions install 300 version_test.py)
  ik_install_test(deb package 900 package_test.py)
  # The README's quick start and install section on a plain bookworm made
  # by mmdebstrap (scripts/run.sh there, with this machine's compiler cache).
  ik_install_test(quick_start package 2400 quick_start_test.py)
endif()
# --- end of install and package tests ---------------------------------------

# --- attack tests: known HTTP/2 and TCP attacks on the gRPC port -------------
# tests/attack/*_test.py (python3-h2 clients from 127.0.0.2 and up, a probe
# from 127.0.0.1) against the built ikd: connection floods under lowered
# descriptor limits, rapid reset, header bombs, half-open floods. They judge
# memory and timing of a whole ikd, so they run alone (RUN_SERIAL) and only
# in plain builds (sanitizers change both): label "attack".
if(IK_SANITIZE STREQUAL "")
  function(ik_attack_test name script)
    add_test(NAME attack.${name}
             COMMAND /usr/bin/python3 -W ignore::ResourceWarning
                     ${CMAKE_CURRENT_SOURCE_DIR}/attack/${script})
    set_tests_properties(attack.${name} PROPERTIES
      SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS attack RUN_SERIAL TRUE
      ENVIRONMENT "IK_SOURCE_DIR=${PROJECT_SOURCE_DIR};IK_IKD=$<TARGET_FILE:ikd>;IK_IK=$<TARGET_FILE:ik>;PYTHONDONTWRITEBYTECODE=1")
  endfunction()
  ik_attack_test(connection_flood connection_flood_test.py)
  ik_attack_test(rapid_reset rapid_reset_test.py)
  ik_attack_test(header_bomb header_bomb_test.py)
  # HAProxy (docker/edge/haproxy.cfg) in front of ikd, the rapid reset
  # attack through it.
  ik_attack_test(edge_proxy edge_proxy_test.py)
endif()
# --- end of attack tests -----------------------------------------------------

# --- lint: every tracked C++ source formatted as .clang-format says ----------
# Once, in the normal phase (the sources do not change with the build).
if(IK_SANITIZE STREQUAL "" AND NOT IK_FUZZ)
  add_test(NAME lint.clang_format
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
  set_tests_properties(lint.clang_format PROPERTIES LABELS lint TIMEOUT 120)
endif()

# --- fuzzing: the libFuzzer target (IK_FUZZ=ON), else its corpus replay ------
add_subdirectory(fuzz)

# --- browser test: the playground in Chromium (ctest -L browser) -----------
add_subdirectory(browser)
