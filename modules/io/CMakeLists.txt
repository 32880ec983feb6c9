gmnf_module(NAME io
  SOURCES src/atomic_file.cpp src/mesh_io.cpp src/cloud_io.cpp src/detail/text.cpp
          src/obj.cpp src/off.cpp src/stl.cpp src/ply.cpp src/pcd.cpp src/report_check.cpp
  DEPENDS gmnf::core
  PRIVATE_DEPENDS gmnf_pcl_libraries)
target_include_directories(gmnf_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
