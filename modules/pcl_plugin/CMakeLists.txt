# libgmnf_pcl_plugin.so: PCL's PCD reader, normal estimation and greedy
# projection behind plain types (gmnf/core/pcl_plugin.hpp), loaded by core on
# first use so that only processes that need PCL load its ~70 libraries.
add_library(gmnf_pcl_plugin MODULE src/pcl_plugin.cpp)
set_target_properties(gmnf_pcl_plugin PROPERTIES
  OUTPUT_NAME gmnf_pcl_plugin PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/gmnf
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(gmnf_pcl_plugin PRIVATE ${PROJECT_SOURCE_DIR}/modules/core/include)
target_link_libraries(gmnf_pcl_plugin PRIVATE Eigen3::Eigen gmnf_pcl_libraries OpenMP::OpenMP_CXX)
gmnf_apply_options(gmnf_pcl_plugin)
install(TARGETS gmnf_pcl_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/gmnf COMPONENT runtime)
