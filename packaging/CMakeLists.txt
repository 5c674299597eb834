# Installation and packaging. `cmake --install` installs the binaries and, for
# programs that embed the solver, the solver library with its public headers
# and its CMake and pkg-config packages; `cpack` makes the Debian packages.
# docs/install.md is the guide for users.
#
# Components, and the Debian package each goes into:
#   runtime      bin/ikd, bin/ik, bin/ik-verify                        ikd
#   service      the systemd unit and /etc/default/ikd                 ikd
#   development  lib/libikd_solver.a, include/ik/*.h,                  ikd-dev
#                lib/cmake/ikd/, lib/pkgconfig/ikd-solver.pc
# `service` is EXCLUDE_FROM_ALL: its files have absolute paths (/etc,
# /lib/systemd) that only make sense in the package, so a plain
# `cmake --install build --prefix DIR` writes nothing outside DIR.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(IK_CMAKE_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ikd)

install(TARGETS ikd ik ik-verify
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# --- the solver library for embedders: find_package(ikd) -> ikd::solver -----
install(TARGETS ik_solver EXPORT ikdTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
  FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
                   COMPONENT development)
install(EXPORT ikdTargets NAMESPACE ikd:: DESTINATION ${IK_CMAKE_PACKAGE_DIR}
        COMPONENT development)
configure_package_config_file(ikdConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ikdConfig.cmake
  INSTALL_DESTINATION ${IK_CMAKE_PACKAGE_DIR})
# find_package(ikd 0.1) accepts any 0.x at or above 0.1.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ikdConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ikdConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ikdConfigVersion.cmake
        DESTINATION ${IK_CMAKE_PACKAGE_DIR} COMPONENT development)
# The .pc file finds its prefix from its own location (${pcfiledir}), so the
# installed tree stays relocatable like the CMake package.
file(RELATIVE_PATH IK_PC_PREFIX_FROM_PCFILEDIR
     /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" IK_PC_PREFIX_FROM_PCFILEDIR
       "${IK_PC_PREFIX_FROM_PCFILEDIR}")
configure_file(ikd-solver.pc.in ${CMAKE_CURRENT_BINARY_DIR}/ikd-solver.pc
               @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ikd-solver.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT development)

# --- the service: package only (see the component table above) -------------
install(FILES ikd.service DESTINATION /lib/systemd/system
        COMPONENT service EXCLUDE_FROM_ALL)
install(FILES ikd.default DESTINATION /etc/default RENAME ikd
        COMPONENT service EXCLUDE_FROM_ALL)

# --- Debian packages: cpack --config <build>/CPackConfig.cmake --------------
# The version is project(VERSION); Depends of ikd comes from dpkg-shlibdeps
# on the binaries (dpkg-dev), plus adduser for the maintainer scripts.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ikd)
set(CPACK_PACKAGE_CONTACT "ikd maintainers <ikd@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime service development)
set(CPACK_COMPONENT_RUNTIME_GROUP server)
set(CPACK_COMPONENT_SERVICE_GROUP server)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_SERVER_PACKAGE_NAME ikd)
set(CPACK_DEBIAN_SERVER_PACKAGE_SECTION net)
set(CPACK_DEBIAN_SERVER_PACKAGE_DEPENDS adduser)
# Descriptions: the summary line, then the long description.
set(CPACK_DEBIAN_SERVER_DESCRIPTION
    "analytic two-bone inverse kinematics as a gRPC service
ikd solves two-bone limbs (planar and spatial, with joint limits, stretch
and soft IK) in closed form over gRPC and HTTP/JSON, with health checks and
Prometheus metrics. Includes the ik client and the ik-verify checker, and
a systemd unit (ikd.service) configured in /etc/default/ikd.")
set(CPACK_DEBIAN_SERVER_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles)

set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME ikd-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_DESCRIPTION
    "the ikd solver library for programs that embed it
A static library (ikd::solver in CMake, ikd-solver in pkg-config) and its
headers (<ik/two_bone_solver.h>, <ik/two_bone_3d.h>, ...): the analytic
two-bone IK solver of ikd, in process, without gRPC.")
include(CPack)
