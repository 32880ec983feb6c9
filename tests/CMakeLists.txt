# One Catch2 executable per test file (tests/test_<name>.cpp), each linked
# against every module; catch_discover_tests lists every test case in ctest.
include(Catch)

add_library(gmnf_test_main OBJECT support/catch_main.cpp)
target_link_libraries(gmnf_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(gmnf_test_main PUBLIC
  GMNF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GMNF_BINARY_DIR="${PROJECT_BINARY_DIR}"
  GMNF_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
target_include_directories(gmnf_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
gmnf_apply_options(gmnf_test_main)

file(GLOB GMNF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source IN LISTS GMNF_TEST_SOURCES)
  get_filename_component(name ${source} NAME_WE)
  if(name STREQUAL "test_pcl" AND NOT TARGET gmnf_pcl)
    continue()
  endif()
  add_executable(${name} ${source} support/test_support.cpp $<TARGET_OBJECTS:gmnf_test_main>)
  target_link_libraries(${name} PRIVATE gmnf_test_main)
  foreach(module IN LISTS GMNF_MODULES)
    if(TARGET gmnf_${module})
      target_link_libraries(${name} PRIVATE gmnf_${module})
    endif()
  endforeach()
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  if(name STREQUAL "test_pcl")
    target_link_libraries(${name} PRIVATE gmnf_pcl)
    add_dependencies(${name} gmnf_pcl_example gmnf)
  endif()
  gmnf_apply_options(${name})
  gmnf_use_huge_page_new(${name})  # as in the gmnf executable
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # Test cases tagged [shared] read ../shared/data and exit 77 (skipped) when it is absent.
  catch_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "GMNF_BIN=${PROJECT_BINARY_DIR}/bin/gmnf")
endforeach()

# test_core compares max_pairwise_squared_distance with a plain loop bit for bit;
# the loop must not be fused into multiply-adds either (e.g. with -march=native).
set_source_files_properties(test_core.cpp PROPERTIES
  COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

# ctest passes test names to Catch as arguments: a name with ';' or a leading
# '--' would silently run nothing. This test fails loudly instead.
set(GMNF_TEST_EXECUTABLES "")
foreach(source IN LISTS GMNF_TEST_SOURCES)
  get_filename_component(name ${source} NAME_WE)
  if(NOT TARGET ${name})
    continue()
  endif()
  list(APPEND GMNF_TEST_EXECUTABLES "$<TARGET_FILE:${name}>")
endforeach()
string(REPLACE ";" "|" GMNF_TEST_EXECUTABLES "${GMNF_TEST_EXECUTABLES}")
add_test(NAME test_names_are_ctest_safe
  COMMAND ${CMAKE_COMMAND} "-DEXECUTABLES=${GMNF_TEST_EXECUTABLES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_test_names.cmake)

# The batch workflow (pipelines/batch/Snakefile) run by Snakemake on generated
# inputs, one of them broken; skipped (77) when snakemake is not installed.
find_program(GMNF_PYTHON3 NAMES python3)
if(GMNF_PYTHON3)
  add_test(NAME batch_workflow
    COMMAND ${GMNF_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/batch/test_batch_workflow.py
            --gmnf $<TARGET_FILE:gmnf> --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(batch_workflow PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
    ENVIRONMENT "OMP_WAIT_POLICY=passive")
else()
  message(STATUS "python3 not found: the batch_workflow test is not registered")
endif()

# Installation: (not in sanitizer builds, which build only some targets)
if(NOT GMNF_SANITIZE AND NOT GMNF_FUZZ)
# `cmake --install` of this build into build/install-test/prefix
# (the built libraries are copied, not rebuilt), then an outside project is
# configured, built and run against it (tests/install/consumer).
add_test(NAME install_package
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${PROJECT_BINARY_DIR}/install-test
          -DSOURCE=${PROJECT_SOURCE_DIR} "-DPYTHON=$<$<TARGET_EXISTS:gmnf_python>:${GMNF_PYTHON_INTERPRETER}>"
          -DPYTHON_DIR=${GMNF_PYTHON_INSTALL_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
set_tests_properties(install_package PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=passive"
  RESOURCE_LOCK cmake_install)
# The Debian package: cpack -G DEB, its contents list and Depends.
find_program(GMNF_DPKG_DEB dpkg-deb)
if(GMNF_DPKG_DEB)
  add_test(NAME debian_package
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DPYTHON_MODULE=$<TARGET_EXISTS:gmnf_python>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_deb.cmake)
  set_tests_properties(debian_package PROPERTIES TIMEOUT 600 RESOURCE_LOCK cmake_install)
endif()
endif()

# The Python module: pytest on build/python with the interpreter it was built for.
if(TARGET gmnf_python)
  add_test(NAME python_module
    COMMAND ${GMNF_PYTHON_INTERPRETER} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GMNF_BIN=$<TARGET_FILE:gmnf>;GMNF_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_WAIT_POLICY=passive")
endif()

# docs/stages.md is generated by `gmnf stages --markdown`; this fails when the
# committed file differs (the declarations changed and the docs were not regenerated).
add_test(NAME stage_reference_is_current
  COMMAND ${CMAKE_COMMAND} -DGMNF=$<TARGET_FILE:gmnf> -DDOC=${PROJECT_SOURCE_DIR}/docs/stages.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_stage_reference.cmake)
