# A program that uses sdfc as a library, built against the installed package:
#   cmake --install build --prefix $HOME/.local
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=$HOME/.local
#   cmake --build build-embed && build-embed/embed out
# (Not part of sdfc's own build: examples are for users; tests/unit/install_test.cpp builds it.)
cmake_minimum_required(VERSION 3.16)
project(embed LANGUAGES CXX)

find_package(sdfc REQUIRED)
add_executable(embed main.cpp)
target_link_libraries(embed sdfc::sdfc)
target_compile_features(embed PRIVATE cxx_std_20)  # main.cpp's designated initialisers (the headers need C++17)
