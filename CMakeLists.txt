cmake_minimum_required(VERSION 3.18)
project(gmnf VERSION 0.1.0 DESCRIPTION "Guided mesh normal filtering for 3D scans" LANGUAGES C CXX)  # C: VTK, pulled in by PCL, looks for MPI::MPI_C

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(GMNF_WERROR "Treat warnings in the project's own code as errors" OFF)
option(GMNF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GMNF_BUILD_TESTS "Build the Catch2 test suite" ON)
option(GMNF_PYTHON "Build the Python module gmnf (pybind11, numpy; modules/python)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(GmnfDependencies)
include(GmnfModule)

# Modules, in dependency order (each folder owns one concern, see ../shared/GUIDE.md).
set(GMNF_MODULES core io neighbors noise generate metrics filter triangulate render pipeline)
set(GMNF_SKIP_MODULES "" CACHE STRING "Modules to leave out of this build (development aid)")
list(REMOVE_ITEM GMNF_MODULES ${GMNF_SKIP_MODULES})
foreach(module IN LISTS GMNF_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/modules/${module}/CMakeLists.txt)
    add_subdirectory(modules/${module})
  endif()
endforeach()
add_subdirectory(modules/pcl_plugin)  # PCL, loaded at run time by core
# The embedding layers: PCL types in and out (modules/pcl) and the Python
# module (modules/python). Unlike the modules above they are linked only into
# what uses them, not into the CLI and every test executable.
set(GMNF_EMBEDDING_MODULES pcl)
if(GMNF_PYTHON AND NOT GMNF_SANITIZE AND NOT GMNF_FUZZ)  # a sanitized module would need the runtime preloaded
  list(APPEND GMNF_EMBEDDING_MODULES python)
endif()
foreach(module IN LISTS GMNF_EMBEDDING_MODULES)
  if(NOT module IN_LIST GMNF_SKIP_MODULES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/modules/${module}/CMakeLists.txt)
    add_subdirectory(modules/${module})
  endif()
endforeach()
add_subdirectory(modules/cli)
include(GmnfPackage)  # install rules, the CMake package, cpack

if(GMNF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GMNF_FUZZ)  # libFuzzer targets (clang), run by scripts/fuzz
  add_subdirectory(tests/fuzz)
endif()
