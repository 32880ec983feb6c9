# Point cloud to mesh. PCL's steps run in libgmnf_pcl_plugin.so (modules/pcl_plugin).
gmnf_module(NAME triangulate
  SOURCES src/triangulate.cpp src/normals.cpp src/orientation.cpp src/outward_orientation.cpp
          src/mesh_repair.cpp src/pcl_steps.cpp
  DEPENDS gmnf::core gmnf::neighbors gmnf::metrics
  PRIVATE_DEPENDS OpenMP::OpenMP_CXX)
