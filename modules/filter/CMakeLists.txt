# The guided normal filter and the denoisers it is compared with (one file each).
file(GLOB_RECURSE GMNF_FILTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
gmnf_module(NAME filter
  SOURCES ${GMNF_FILTER_SOURCES}
  DEPENDS gmnf::core gmnf::neighbors gmnf::noise OpenMP::OpenMP_CXX)

add_executable(gmnf_bench_filter bench/filter_bench.cpp)
target_link_libraries(gmnf_bench_filter PRIVATE gmnf_filter gmnf_io OpenMeshTools)
gmnf_use_huge_page_new(gmnf_bench_filter)
gmnf_apply_options(gmnf_bench_filter)

add_executable(gmnf_denoise_example examples/denoise_example.cpp)
target_link_libraries(gmnf_denoise_example PRIVATE gmnf_filter gmnf_io)
set_target_properties(gmnf_denoise_example PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
gmnf_apply_options(gmnf_denoise_example)
