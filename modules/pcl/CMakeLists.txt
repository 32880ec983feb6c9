# PCL types in and out: pcl::PolygonMesh and pcl::PointCloud <-> gmnf's mesh
# and cloud, and the guided filter on a pcl::PolygonMesh. The only module that
# exposes PCL in its public header (the filter itself stays free of PCL).
gmnf_module(NAME pcl
  SOURCES src/pcl.cpp
  DEPENDS gmnf::core gmnf::filter gmnf_pcl_libraries)

# The PCL-tutorial-style example (read a PCD, greedy projection, gmnf's
# filter), built with the library and run by the tests (pcl_example).
add_executable(gmnf_pcl_example examples/greedy_projection_denoise.cpp)
target_link_libraries(gmnf_pcl_example PRIVATE gmnf_pcl)
gmnf_apply_options(gmnf_pcl_example)
set_target_properties(gmnf_pcl_example PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
