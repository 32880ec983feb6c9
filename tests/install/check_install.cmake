# ctest install_package: installs the already built tree into WORK/prefix
# (cmake --install: nothing is rebuilt), then configures, builds and runs an
# outside project (consumer/) against it, and runs the installed `gmnf run demo`
# from a folder without pipelines/ to check it finds its share/gmnf.
#   cmake -DBUILD=... -DWORK=... -DSOURCE=... -P check_install.cmake
cmake_minimum_required(VERSION 3.19)
foreach(v BUILD WORK SOURCE)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check_install.cmake: -D${v}= is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/run)
set(prefix ${WORK}/prefix)

execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix}
  OUTPUT_QUIET COMMAND_ERROR_IS_FATAL ANY)
foreach(file bin/gmnf include/gmnf/filter/guided_filter.hpp include/gmnf/core/mesh.hpp
             share/gmnf/pipelines/demo.yaml share/gmnf/config/scan.yaml share/gmnf/samples/block.ply)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "not installed: ${prefix}/${file}")
  endif()
endforeach()
file(GLOB_RECURSE config LIST_DIRECTORIES false ${prefix}/*/gmnfConfig.cmake)
file(GLOB_RECURSE libraries LIST_DIRECTORIES false ${prefix}/*/libgmnf_filter.a)
if(NOT config OR NOT libraries)
  message(FATAL_ERROR "gmnfConfig.cmake or libgmnf_filter.a missing under ${prefix}")
endif()

execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE}/tests/install/consumer -B ${WORK}/consumer
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
  OUTPUT_QUIET COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/consumer COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND ${WORK}/consumer/consumer OUTPUT_VARIABLE out COMMAND_ERROR_IS_FATAL ANY)
message(STATUS "${out}")
if(NOT out MATCHES "consumer: faces [1-9][0-9]*, iterations 2")
  message(FATAL_ERROR "unexpected output of the consumer: ${out}")
endif()

# The installed executable finds its pipelines, presets and samples by itself.
execute_process(COMMAND ${prefix}/bin/gmnf run demo --set OUT=${WORK}/run --quiet
  WORKING_DIRECTORY ${WORK}/run OUTPUT_VARIABLE out COMMAND_ERROR_IS_FATAL ANY)
if(NOT EXISTS ${WORK}/run/demo_denoised.ply)
  message(FATAL_ERROR "installed `gmnf run demo` wrote no demo_denoised.ply: ${out}")
endif()
file(WRITE ${WORK}/run/mine.yaml "include: scan\npipeline:\n  - type: readers.mesh\n    filename: ${prefix}/share/gmnf/samples/block.ply\n  - type: filters.guided\n")
execute_process(COMMAND ${prefix}/bin/gmnf run ${WORK}/run/mine.yaml --validate
  WORKING_DIRECTORY ${WORK} OUTPUT_VARIABLE out COMMAND_ERROR_IS_FATAL ANY)
if(NOT out MATCHES "preset [^\n]*config/scan.yaml")
  message(FATAL_ERROR "an own pipeline's `include: scan` did not use the installed preset:\n${out}")
endif()
# The Python module, when built, imports from the prefix's Python path.
if(PYTHON)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR}
                          ${PYTHON} -c "import gmnf; print(gmnf.__file__, gmnf.__version__)"
    WORKING_DIRECTORY ${WORK} OUTPUT_VARIABLE out COMMAND_ERROR_IS_FATAL ANY)
  if(NOT out MATCHES "^${prefix}/${PYTHON_DIR}/gmnf")
    message(FATAL_ERROR "the installed Python module was not the one imported: ${out}")
  endif()
endif()
message(STATUS "install_package: ok")
