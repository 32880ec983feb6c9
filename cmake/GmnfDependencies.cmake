# Finds every third-party dependency. A missing one fails at configure time
# naming the Debian package that provides it (scripts/setup installs them all).

macro(gmnf_require found_var package debian_package)
  if(NOT ${found_var})
    message(FATAL_ERROR
      "gmnf: ${package} was not found. Install the Debian package '${debian_package}' "
      "(sudo apt-get install -y --no-install-recommends ${debian_package}) or run scripts/setup.")
  endif()
endmacro()

find_package(Eigen3 3.4 QUIET NO_MODULE)
gmnf_require(Eigen3_FOUND "Eigen3 3.4" libeigen3-dev)

find_package(OpenMesh QUIET)
if(NOT OpenMesh_FOUND)
  # Debian's libopenmesh-dev ships headers and libraries; find them directly if no config is found.
  find_path(OPENMESH_INCLUDE_DIR OpenMesh/Core/Mesh/TriMeshT.hh)
  find_library(OPENMESH_CORE_LIBRARY NAMES OpenMeshCore)
  if(OPENMESH_INCLUDE_DIR AND OPENMESH_CORE_LIBRARY)
    set(OpenMesh_FOUND TRUE)
  endif()
endif()
gmnf_require(OpenMesh_FOUND "OpenMesh 9 (OpenMeshCore)" libopenmesh-dev)
if(NOT TARGET OpenMeshCore)
  add_library(OpenMeshCore UNKNOWN IMPORTED)
  set_target_properties(OpenMeshCore PROPERTIES
    IMPORTED_LOCATION ${OPENMESH_CORE_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${OPENMESH_INCLUDE_DIR}
    INTERFACE_COMPILE_DEFINITIONS _USE_MATH_DEFINES)
endif()

find_package(PkgConfig QUIET)
find_path(FLANN_INCLUDE_DIR flann/flann.hpp)
gmnf_require(FLANN_INCLUDE_DIR "FLANN 1.9" libflann-dev)
find_path(LZ4_INCLUDE_DIR lz4.h)
find_library(LZ4_LIBRARY NAMES lz4)
gmnf_require(LZ4_LIBRARY "LZ4 (needed by FLANN's headers)" liblz4-dev)
add_library(gmnf_flann INTERFACE)
target_include_directories(gmnf_flann SYSTEM INTERFACE ${FLANN_INCLUDE_DIR} ${LZ4_INCLUDE_DIR})
target_link_libraries(gmnf_flann INTERFACE ${LZ4_LIBRARY})

find_package(yaml-cpp 0.7 QUIET)
gmnf_require(yaml-cpp_FOUND "yaml-cpp 0.7" libyaml-cpp-dev)

find_package(CLI11 QUIET)
gmnf_require(CLI11_FOUND "CLI11" libcli11-dev)

find_package(nlohmann_json 3 QUIET)
gmnf_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

find_package(OpenMP QUIET)
gmnf_require(OpenMP_CXX_FOUND "OpenMP" "libomp-dev (or g++'s libgomp)")

if(GMNF_BUILD_TESTS)
  find_package(Catch2 2.13 QUIET)
  gmnf_require(Catch2_FOUND "Catch2 2.13" catch2)
endif()

# PCL last: its config is slow and pulls in many packages of its own.
find_package(PCL 1.13 QUIET COMPONENTS common io search kdtree features surface)
gmnf_require(PCL_FOUND "PCL 1.13 (common io search kdtree features surface)" libpcl-dev)
# gmnf_pcl_libraries: PCL's headers and libraries, for the modules that use
# PCL (gmnf_pcl is the adapter module modules/pcl).
add_library(gmnf_pcl_libraries INTERFACE)
target_include_directories(gmnf_pcl_libraries SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(gmnf_pcl_libraries INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(gmnf_pcl_libraries INTERFACE ${PCL_DEFINITIONS})

# The two interface targets above are exported with the modules (static
# libraries need their private dependencies at link time): gmnf::pcl_libraries
# and gmnf::flann. The package's config finds PCL, LZ4 and the others again.
set_target_properties(gmnf_pcl_libraries PROPERTIES EXPORT_NAME pcl_libraries)
set_target_properties(gmnf_flann PROPERTIES EXPORT_NAME flann)
install(TARGETS gmnf_pcl_libraries gmnf_flann EXPORT gmnfTargets)
