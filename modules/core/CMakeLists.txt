gmnf_module(NAME core
  SOURCES src/error.cpp src/log.cpp src/mesh.cpp src/geometry.cpp src/huge_pages.cpp src/batch_exp.cpp
  DEPENDS Eigen3::Eigen OpenMeshCore)
target_compile_definitions(gmnf_core PUBLIC GMNF_VERSION="${PROJECT_VERSION}")
