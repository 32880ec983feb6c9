# Point cloud to mesh. PCL stays private and inside src/pcl_steps.cpp.
gmnf_module(NAME triangulate
  SOURCES src/triangulate.cpp src/normals.cpp src/orientation.cpp src/outward_orientation.cpp
          src/mesh_repair.cpp           src/pcl_steps.cpp
  DEPENDS gmnf::core gmnf::neighbors gmnf::metrics
  PRIVATE_DEPENDS gmnf_pcl_libraries OpenMP::OpenMP_CXX)
