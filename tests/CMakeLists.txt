find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(sdfc_tests
  unit/test_util.cpp
  unit/gl_util.cpp
  unit/browser_util.cpp
  unit/lexer_test.cpp
  unit/parser_test.cpp
  unit/grammar_test.cpp
  unit/ir_test.cpp
  unit/ops_conformance_test.cpp
  unit/interp_dispatch_test.cpp
  unit/primitives_test.cpp
  unit/lang_test.cpp
  unit/examples_test.cpp
  unit/bad_input_test.cpp
  unit/cli_test.cpp
  unit/cli_manners_test.cpp
  unit/crosscheck_test.cpp
  unit/error_view_test.cpp
  unit/glsl_test.cpp
  unit/gl_test.cpp
  unit/limits_test.cpp
  unit/readme_test.cpp
  unit/docs_test.cpp
  unit/output_test.cpp
  unit/bounded_work_test.cpp
  unit/messages_test.cpp
  unit/shader_budget_test.cpp
  unit/nan_test.cpp
  unit/roots_test.cpp
  unit/blocks_test.cpp
  unit/render_cpu_test.cpp
  unit/scene_differential_test.cpp
  unit/render_lighting_test.cpp
  unit/render_look_test.cpp
  unit/framing_test.cpp
  unit/render_cli_test.cpp
  unit/scene_settings_test.cpp
  unit/ranges_test.cpp
  unit/hoist_test.cpp
  unit/far_origin_test.cpp
  unit/far_time_test.cpp
  unit/far_noise_test.cpp
  unit/extremes_test.cpp
  unit/input_numbers_test.cpp
  unit/knobs_test.cpp
  unit/render_double_test.cpp
  unit/tradeoff_test.cpp
  unit/tradeoff_sweep_test.cpp
  unit/escape_test.cpp
  unit/emit_needed_test.cpp
  unit/detail_test.cpp
  unit/lipschitz_test.cpp
  unit/step_bounds_test.cpp
  unit/audit_test.cpp
  unit/prune_test.cpp
  unit/instancing_test.cpp
  unit/grid_test.cpp
  unit/parallel_test.cpp
  unit/eval_io_test.cpp
  unit/march_accel_test.cpp
  unit/cells_test.cpp
  unit/conditions_test.cpp
  unit/iterate_test.cpp
  unit/reroll_test.cpp
  unit/vocabulary_test.cpp
  unit/axes_test.cpp
  unit/teach_test.cpp
  unit/fixit_test.cpp
  unit/import_test.cpp
  unit/targets_test.cpp
  unit/viewer_test.cpp
  unit/mesh_test.cpp
  unit/install_test.cpp
  unit/frame_test.cpp
  unit/fuzz_dict_test.cpp
  fuzz/dictionary.cpp
)
# The driver's output module is tested as a unit too (an injected name source).
target_sources(sdfc_tests PRIVATE ${PROJECT_SOURCE_DIR}/driver/output.cpp)
target_include_directories(sdfc_tests PRIVATE ${PROJECT_SOURCE_DIR}/driver ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_compile_options(sdfc_tests PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_tests PRIVATE sdfc_render sdfc_oracle GTest::gtest_main)
target_compile_definitions(sdfc_tests PRIVATE
  SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SDFC_BINARY="$<TARGET_FILE:sdfc>")
add_dependencies(sdfc_tests sdfc)
# The vulkan target is drawn on Mesa's lavapipe by a small host of the tests'
# own (unit/vulkan_util.h) where the Vulkan loader and headers are installed
# (setup.sh installs them); without them those tests say so and skip.
find_package(Vulkan)
if(Vulkan_FOUND)
  target_sources(sdfc_tests PRIVATE unit/vulkan_util.cpp)
  target_link_libraries(sdfc_tests PRIVATE Vulkan::Vulkan)
  set_source_files_properties(unit/targets_test.cpp PROPERTIES COMPILE_DEFINITIONS SDFC_HAVE_VULKAN=1)
endif()
# A test that hangs fails after 15 minutes instead of holding CI to its limit.
gtest_discover_tests(sdfc_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)

# The fuzzers' dictionary is generated from the language's tables
# (fuzz/dictionary.h): `fuzz-dict` rewrites the committed fuzz/sdf.dict, which
# unit/fuzz_dict_test.cpp compares with the generator's output.
add_executable(sdfc_fuzz_dict fuzz/write_dict.cpp fuzz/dictionary.cpp)
target_compile_options(sdfc_fuzz_dict PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_fuzz_dict PRIVATE sdfc_compiler)
add_custom_target(fuzz-dict
  COMMAND sdfc_fuzz_dict > ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/sdf.dict
  DEPENDS sdfc_fuzz_dict
  COMMENT "Writing tests/fuzz/sdf.dict")

# The editor grammar's tests read it with Oniguruma (TextMate's regex engine),
# in a binary of their own: libonig exports the POSIX regcomp/regexec, which
# would take the place of glibc's for Mesa's driconf in a process that makes
# GL contexts (under ASan, whose regexec interceptor reaches glibc's, Mesa
# then waits forever on a lock of a regex glibc did not compile).
find_path(SDFC_ONIG_INCLUDE_DIR oniguruma.h REQUIRED)
find_library(SDFC_ONIG_LIBRARY onig REQUIRED)
add_executable(sdfc_editors_tests unit/editors_test.cpp unit/test_util.cpp)
target_include_directories(sdfc_editors_tests PRIVATE ${PROJECT_SOURCE_DIR}/driver ${SDFC_ONIG_INCLUDE_DIR})
target_compile_options(sdfc_editors_tests PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_editors_tests PRIVATE sdfc_render sdfc_editors ${SDFC_ONIG_LIBRARY}
  GTest::gtest_main)
target_compile_definitions(sdfc_editors_tests PRIVATE
  SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SDFC_BINARY="$<TARGET_FILE:sdfc>")
add_dependencies(sdfc_editors_tests sdfc)
gtest_discover_tests(sdfc_editors_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)

# The throughput benchmark: a program, not a test (see BENCHMARKS.md).
add_executable(sdfc_bench bench/eval_bench.cpp)
target_compile_options(sdfc_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_bench PRIVATE sdfc_compiler)
target_compile_definitions(sdfc_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SDFC_BINARY="$<TARGET_FILE:sdfc>")

# The backend and runtime benchmark: a program, not a test (see BENCHMARKS.md).
add_executable(sdfc_render_bench bench/render_bench.cpp)
target_compile_options(sdfc_render_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_render_bench PRIVATE sdfc_render)
target_compile_definitions(sdfc_render_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The shader compile benchmark: a program, not a test (see BENCHMARKS.md).
add_executable(sdfc_compile_bench bench/compile_bench.cpp)
target_compile_options(sdfc_compile_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_compile_bench PRIVATE sdfc_render)
target_compile_definitions(sdfc_compile_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SDFC_BINARY="$<TARGET_FILE:sdfc>")

# The numerics benchmark: float against double per example, and the far-from-origin renders (see BENCHMARKS.md).
add_executable(sdfc_numerics_bench bench/numerics_bench.cpp)
target_compile_options(sdfc_numerics_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_numerics_bench PRIVATE sdfc_render sdfc_oracle)
target_compile_definitions(sdfc_numerics_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The scale benchmark: unions of 1 to 10,000 primitives, compile and frame times (see BENCHMARKS.md).
add_executable(sdfc_scale_bench bench/scale_bench.cpp)
target_compile_options(sdfc_scale_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_scale_bench PRIVATE sdfc_render)
target_compile_definitions(sdfc_scale_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SDFC_BINARY="$<TARGET_FILE:sdfc>")

# The interpreter against a native C++ twin of one example (see BENCHMARKS.md).
add_executable(sdfc_native_bench bench/native_bench.cpp bench/native_fast.cpp)
target_compile_options(sdfc_native_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_native_bench PRIVATE sdfc_compiler)
# The native twin as anyone would build it: -O3 -march=native, FMA contraction
# on (GCC's default; the library's -ffp-contract=off is overridden here only).
set_source_files_properties(bench/native_bench.cpp PROPERTIES COMPILE_OPTIONS "-O3;-march=native;-ffp-contract=fast")
set_source_files_properties(bench/native_fast.cpp PROPERTIES COMPILE_OPTIONS "-O3;-march=native;-ffp-contract=fast;-fno-math-errno")
target_compile_definitions(sdfc_native_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SDFC_BINARY="$<TARGET_FILE:sdfc>")

# The step-count benchmark: derived local bounds against a global factor, over-relaxation against plain sphere tracing, at equal error (see BENCHMARKS.md).
add_executable(sdfc_steps_bench bench/steps_bench.cpp)
target_compile_options(sdfc_steps_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_steps_bench PRIVATE sdfc_render)
target_compile_definitions(sdfc_steps_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The fbm level-of-detail benchmark: LOD on against off by distance (see BENCHMARKS.md).
add_executable(sdfc_lod_bench bench/lod_bench.cpp)
target_compile_options(sdfc_lod_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_lod_bench PRIVATE sdfc_render)

# The loop benchmark: where a loop stays a loop in the shader, unrolled against rolled (see BENCHMARKS.md).
add_executable(sdfc_loop_bench bench/loop_bench.cpp)
target_compile_options(sdfc_loop_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_loop_bench PRIVATE sdfc_render)
target_compile_definitions(sdfc_loop_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SDFC_BINARY="$<TARGET_FILE:sdfc>")

# Benchmarks of issue 13's parts (programs, not tests: BENCHMARKS.md).
# ---- mesh bench ----
# Mesh export time and triangles per example and resolution (see BENCHMARKS.md).
add_executable(sdfc_mesh_bench bench/mesh_bench.cpp)
target_compile_options(sdfc_mesh_bench PRIVATE ${SDFC_WARNINGS})
target_link_libraries(sdfc_mesh_bench PRIVATE sdfc_compiler sdfc_render)
target_compile_definitions(sdfc_mesh_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# libfive's mesher on the same shapes, only against a libfive built apart:
# -DSDFC_LIBFIVE_DIR=<its source folder>, with its build in <that>/../build.
set(SDFC_LIBFIVE_DIR "" CACHE PATH "a libfive source tree (built in ../build) for sdfc_libfive_bench")
if(SDFC_LIBFIVE_DIR)
  find_library(SDFC_LIBFIVE_LIB five PATHS ${SDFC_LIBFIVE_DIR}/../build/libfive/src REQUIRED NO_DEFAULT_PATH)
  find_package(Eigen3 REQUIRED NO_MODULE)
  add_executable(sdfc_libfive_bench bench/libfive_mesh_bench.cpp)
  target_include_directories(sdfc_libfive_bench PRIVATE ${SDFC_LIBFIVE_DIR}/libfive/include)
  target_link_libraries(sdfc_libfive_bench PRIVATE ${SDFC_LIBFIVE_LIB} Eigen3::Eigen sdfc_compiler)
  # libfive builds itself with -march=native, and Eigen's alignment follows
  # the instruction set: its headers must be read here the same way (else
  # a heap error in the first mesh).
  target_compile_options(sdfc_libfive_bench PRIVATE -march=native)
endif()


# ---- viewer bench ----
# The browser viewer's frame time in headless Chromium: a program, not a test (see BENCHMARKS.md).
add_executable(sdfc_viewer_bench bench/viewer_bench.cpp)
target_compile_options(sdfc_viewer_bench PRIVATE ${SDFC_WARNINGS})
target_compile_definitions(sdfc_viewer_bench PRIVATE SDFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SDFC_BINARY="$<TARGET_FILE:sdfc>")
add_dependencies(sdfc_viewer_bench sdfc)

