cmake_minimum_required(VERSION 3.25)
project(sdfc VERSION 0.1.0 LANGUAGES CXX)

# sdfc: a compiler for signed-distance-field scene files.
# Layers: sdfc_compiler (front end, IR, interpreter, GLSL emitter; links no
# GL), sdfc_glslang (shader validation), sdfc_runtime (headless GL, PNG) ->
# sdfc (the command line).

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
find_package(Threads REQUIRED)
find_package(glslang CONFIG REQUIRED)

# Shader templates are real .glsl files, embedded at configure time as raw
# string literals (editing one re-runs the configure step).
set(SDFC_GLSL_TEMPLATES
  helpers:compiler/glsl/helpers.glsl
  march:compiler/glsl/march.glsl
  probe:compiler/glsl/probe.glsl
  fullscreen_vert:compiler/glsl/fullscreen.vert)
set(SDFC_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(templates "// Generated from compiler/glsl by CMakeLists.txt. Do not edit.\n#pragma once\nnamespace sdf::glsl_templates {\n")
foreach(entry ${SDFC_GLSL_TEMPLATES})
  string(REPLACE ":" ";" pair ${entry})
  list(GET pair 0 name)
  list(GET pair 1 path)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${path} text)
  string(MAKE_C_IDENTIFIER ${name} id)
  string(REPLACE "_" ";" words ${id})
  set(camel "")
  foreach(w ${words})
    string(SUBSTRING ${w} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${w} 1 -1 rest)
    string(APPEND camel ${first}${rest})
  endforeach()
  string(APPEND templates "inline constexpr const char* k${camel} = R\"sdfc(${text})sdfc\";\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
endforeach()
string(APPEND templates "}  // namespace sdf::glsl_templates\n")
file(CONFIGURE OUTPUT ${SDFC_GEN}/glsl_templates.h CONTENT "${templates}" @ONLY)

# Strict warnings everywhere; the interpreter must agree with shaders bit for bit
# where it can, so no FMA contraction and never -ffast-math.
set(SDFC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Werror=switch -Werror=return-type)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND SDFC_WARNINGS -Wno-restrict)  # GCC 12 false positive on "literal" + std::string (GCC PR 105329)
endif()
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
  compiler/glsl.cpp
  compiler/shader_budget.cpp
  compiler/error_bound.cpp
)
target_include_directories(sdfc_compiler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/compiler PRIVATE ${SDFC_GEN})
target_compile_options(sdfc_compiler PRIVATE ${SDFC_WARNINGS} ${SDFC_FP_FLAGS})
target_compile_options(sdfc_compiler PUBLIC ${SDFC_FP_FLAGS})
target_link_libraries(sdfc_compiler PUBLIC glm::glm)
target_compile_definitions(sdfc_compiler PUBLIC SDFC_VERSION="${PROJECT_VERSION}")

# glslang validation: its own library, so the compiler proper stays lean.
add_library(sdfc_glslang STATIC compiler/glsl_validate.cpp)
target_compile_options(sdfc_glslang PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_glslang PUBLIC glslang::glslang glslang::glslang-default-resource-limits Threads::Threads)

# The headless runtime: GL contexts (EGL, OSMesa when found, null), tiled
# rendering into framebuffer objects, the point probe, PNG output.
# EGL directly: FindOpenGL insists on libOpenGL too, which EGL-only use lacks.
find_path(SDFC_EGL_INCLUDE_DIR EGL/egl.h REQUIRED)
find_library(SDFC_EGL_LIBRARY EGL REQUIRED)
find_package(PNG REQUIRED)
find_path(SDFC_OSMESA_INCLUDE_DIR GL/osmesa.h)  # optional: OSMesa is opened at run time
add_library(sdfc_runtime STATIC runtime/gl_context.cpp runtime/renderer.cpp runtime/png_writer.cpp)
target_include_directories(sdfc_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime PRIVATE ${SDFC_EGL_INCLUDE_DIR})
target_compile_options(sdfc_runtime PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_runtime PUBLIC ${SDFC_EGL_LIBRARY} PNG::PNG)
if(SDFC_OSMESA_INCLUDE_DIR)
  target_compile_definitions(sdfc_runtime PRIVATE SDFC_HAVE_OSMESA)
  target_link_libraries(sdfc_runtime PRIVATE ${CMAKE_DL_LIBS})
endif()

add_executable(sdfc compiler/driver/main.cpp compiler/driver/input.cpp compiler/driver/points.cpp compiler/driver/output.cpp)
target_include_directories(sdfc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/compiler/driver)
target_compile_options(sdfc PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc PRIVATE sdfc_compiler sdfc_glslang sdfc_runtime CLI11::CLI11)

option(SDFC_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(SDFC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(SDFC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
