# A program that embeds the ikd solver, built against an installed ikd (the
# ikd-dev package, or `cmake --install` of an ikd build), not its sources:
#   cmake -S examples/embed -B embed-build -DCMAKE_PREFIX_PATH=<ikd prefix>
#   cmake --build embed-build && embed-build/triangle
cmake_minimum_required(VERSION 3.25)
project(ikd_embed_example LANGUAGES CXX)

find_package(ikd 0.1 CONFIG REQUIRED)

add_executable(triangle triangle.cc)
# ikd::solver brings the include path (<ik/...>), C++20 and the libraries.
target_link_libraries(triangle PRIVATE ikd::solver)
# Only so that the program can say which package it was built against.
target_compile_definitions(triangle PRIVATE IKD_VERSION="${ikd_VERSION}")
