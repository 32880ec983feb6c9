# The Python module `gmnf` (pybind11), a thin layer over the public headers,
# built into build/python/ for Debian's python3 and installed under
# GMNF_PYTHON_INSTALL_DIR of the prefix. Another interpreter:
#   cmake -DPython3_EXECUTABLE=/path/to/python3 (it needs numpy and pybind11's headers).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
    "Python interpreter of the gmnf module (default: Debian's, not the first python3 on PATH)")
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
gmnf_require(Python3_FOUND "Python 3 with its headers and numpy (${Python3_EXECUTABLE})"
             "python3-dev python3-numpy")
find_package(pybind11 2.6 CONFIG QUIET)
gmnf_require(pybind11_FOUND "pybind11" pybind11-dev)

pybind11_add_module(gmnf_python MODULE src/gmnf_python.cpp)
set_target_properties(gmnf_python PROPERTIES OUTPUT_NAME gmnf
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(gmnf_python PRIVATE gmnf_pipeline gmnf_filter gmnf_io gmnf_triangulate gmnf_metrics)
gmnf_apply_options(gmnf_python)

# Debian's layout under /usr (lib/python3/dist-packages); with another prefix
# P, add P/<this> to PYTHONPATH.
set(GMNF_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the gmnf Python module, relative to the prefix")
install(TARGETS gmnf_python LIBRARY DESTINATION ${GMNF_PYTHON_INSTALL_DIR} COMPONENT python)
set(GMNF_PYTHON_INTERPRETER ${Python3_EXECUTABLE} PARENT_SCOPE)
