gmnf_module(NAME core
  SOURCES src/error.cpp src/log.cpp src/mesh.cpp src/geometry.cpp src/huge_pages.cpp src/batch_exp.cpp src/min_pairwise_dot.cpp
  DEPENDS Eigen3::Eigen OpenMeshCore)
target_compile_definitions(gmnf_core PUBLIC GMNF_VERSION="${PROJECT_VERSION}")

# Opt-in for executables (gmnf_use_huge_page_new): large blocks of operator new
# on transparent huge pages (see src/huge_page_new.cpp).
add_library(gmnf_huge_page_new OBJECT src/huge_page_new.cpp)
add_library(gmnf::huge_page_new ALIAS gmnf_huge_page_new)
target_link_libraries(gmnf_huge_page_new PRIVATE gmnf_core)
gmnf_apply_options(gmnf_huge_page_new)

# The min_pairwise_dot kernels promise the same rounding on every CPU: no
# fused multiply-add (GCC would fuse the intrinsics' multiplies and adds).
set_source_files_properties(src/min_pairwise_dot.cpp PROPERTIES
  COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
