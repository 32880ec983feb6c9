gmnf_module(NAME io
  SOURCES src/atomic_file.cpp src/mesh_io.cpp src/cloud_io.cpp src/detail/text.cpp
          src/obj.cpp src/off.cpp src/stl.cpp src/ply.cpp src/pcd.cpp src/report_check.cpp
  DEPENDS gmnf::core)
target_include_directories(gmnf_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# Reader and writer throughput (scripts/bench --process).
add_executable(gmnf_bench_io bench/io_bench.cpp)
target_link_libraries(gmnf_bench_io PRIVATE gmnf_io)
gmnf_apply_options(gmnf_bench_io)
gmnf_use_huge_page_new(gmnf_bench_io)
