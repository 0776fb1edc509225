cmake_minimum_required(VERSION 3.25)
project(sdfc VERSION 0.1.0 LANGUAGES CXX)

# sdfc: a compiler for signed-distance-field scene files.
# Layers: sdfc_compiler (front end, IR, interpreter; links no GL) -> sdfc (CLI).
# The headless GL runtime (runtime/) joins with the GLSL backend.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SDFC_BUILD_TESTS "Build the test suite" ON)

find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)

# Strict warnings everywhere; the interpreter must agree with shaders bit for bit
# where it can, so no FMA contraction and never -ffast-math.
set(SDFC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Werror=switch -Werror=return-type
    -Wno-restrict)  # GCC 12 false positive on "literal" + std::string (GCC PR 105329)
set(SDFC_FP_FLAGS -ffp-contract=off -fno-fast-math)

add_library(sdfc_compiler STATIC
  compiler/source.cpp
  compiler/diagnostics.cpp
  compiler/lexer.cpp
  compiler/parser.cpp
  compiler/ast_dump.cpp
  compiler/ir.cpp
  compiler/lower_math.cpp
  compiler/builtins.cpp
  compiler/checker.cpp
  compiler/tape.cpp
  compiler/interp.cpp
  compiler/ir_dump.cpp
  compiler/compile.cpp
)
target_include_directories(sdfc_compiler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/compiler)
target_compile_options(sdfc_compiler PRIVATE ${SDFC_WARNINGS} ${SDFC_FP_FLAGS})
target_compile_options(sdfc_compiler PUBLIC ${SDFC_FP_FLAGS})
target_link_libraries(sdfc_compiler PUBLIC glm::glm)
target_compile_definitions(sdfc_compiler PUBLIC SDFC_VERSION="${PROJECT_VERSION}")

add_executable(sdfc compiler/driver/main.cpp compiler/driver/points.cpp)
target_include_directories(sdfc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/compiler/driver)
target_compile_options(sdfc PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc PRIVATE sdfc_compiler CLI11::CLI11)

if(SDFC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
