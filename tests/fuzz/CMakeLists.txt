# Fuzz targets (libFuzzer, clang only): configure a separate build with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DSDFC_FUZZ=ON
# and see tests/README.md for how to run them. Every target is built with
# AddressSanitizer and UndefinedBehaviorSanitizer.
foreach(target fuzz_frontend fuzz_glsl fuzz_differential fuzz_ranges fuzz_lipschitz fuzz_scene_differential
               fuzz_points fuzz_import fuzz_json)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE sdfc_compiler)
endforeach()
target_link_libraries(fuzz_glsl PRIVATE sdfc_render)
target_link_libraries(fuzz_differential PRIVATE sdfc_oracle)
# The generated-scene differential draws with GL (llvmpipe) and the CPU renderer.
target_link_libraries(fuzz_scene_differential PRIVATE sdfc_render)
# The points readers are the driver's, not a library's.
target_sources(fuzz_points PRIVATE ${PROJECT_SOURCE_DIR}/driver/points.cpp)
target_include_directories(fuzz_points PRIVATE ${PROJECT_SOURCE_DIR}/driver)
