# An outside project built against an installed gmnf (tests/install/check_install.cmake):
#   cmake -S . -B b -DCMAKE_PREFIX_PATH=PREFIX && cmake --build b
cmake_minimum_required(VERSION 3.18)
project(gmnf_consumer LANGUAGES CXX)
find_package(gmnf 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gmnf::filter gmnf::io)
# Where the installed data files are, for the test.
target_compile_definitions(consumer PRIVATE GMNF_INSTALLED_DATA="${gmnf_DATA_DIR}")
