gmnf_module(NAME core
  SOURCES src/error.cpp src/log.cpp src/mesh.cpp src/geometry.cpp src/huge_pages.cpp src/batch_math.cpp src/max_pairwise_distance.cpp src/sort_distinct.cpp
          src/pcl_plugin.cpp src/threads.cpp src/orientation_repair.cpp
  DEPENDS Eigen3::Eigen OpenMeshCore
  PRIVATE_DEPENDS ${CMAKE_DL_LIBS} OpenMP::OpenMP_CXX)
target_compile_definitions(gmnf_core PUBLIC GMNF_VERSION="${PROJECT_VERSION}")

# Opt-in for executables (gmnf_use_huge_page_new): large blocks of operator new
# on transparent huge pages (see src/huge_page_new.cpp).
add_library(gmnf_huge_page_new OBJECT src/huge_page_new.cpp)
add_library(gmnf::huge_page_new ALIAS gmnf_huge_page_new)
target_link_libraries(gmnf_huge_page_new PRIVATE gmnf_core)
gmnf_apply_options(gmnf_huge_page_new)

# The max_pairwise_squared_distance kernels promise the same rounding on every CPU: no
# fused multiply-add (GCC would fuse the intrinsics' multiplies and adds).
set_source_files_properties(src/max_pairwise_distance.cpp PROPERTIES
  COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

# Where src/pcl_plugin.cpp looks for libgmnf_pcl_plugin.so (modules/pcl_plugin).
set_source_files_properties(src/pcl_plugin.cpp PROPERTIES COMPILE_DEFINITIONS
  "GMNF_PCL_PLUGIN_BUILD_PATH=\"${PROJECT_BINARY_DIR}/lib/gmnf/libgmnf_pcl_plugin.so\";GMNF_INSTALL_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\";GMNF_INSTALL_FULL_LIBDIR=\"${CMAKE_INSTALL_FULL_LIBDIR}\"")
add_dependencies(gmnf_core gmnf_pcl_plugin)
