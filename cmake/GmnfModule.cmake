# gmnf_module(NAME name SOURCES ... DEPENDS ... [PRIVATE_DEPENDS ...])
# A module is a static library gmnf_<name> with public headers in
# modules/<name>/include/gmnf/<name>/ and its sources in modules/<name>/src/.

# -Wmaybe-uninitialized: GCC 12 reports false positives inside OpenMesh and Eigen templates at -O2.
set(GMNF_WARNINGS -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(GMNF_WERROR)
  list(APPEND GMNF_WARNINGS -Werror)
endif()

# GMNF_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on every gmnf
# target (modules, tests, the executable); any UB report ends the process, so
# a test that triggers one fails. Third-party libraries (PCL, OpenMesh, FLANN)
# are linked uninstrumented: their code inlined into ours (headers) is checked,
# their compiled code is not, and ASan still sees their heap through malloc.
# GMNF_FUZZ: libFuzzer targets in tests/fuzz (needs clang: CMAKE_CXX_COMPILER=clang++);
# everything is compiled with -fsanitize=fuzzer-no-link,address,undefined.
option(GMNF_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
set(GMNF_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
if(GMNF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "gmnf: GMNF_FUZZ=ON needs clang (cmake -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang); "
                        "Debian packages clang and libclang-rt-14-dev")
  endif()
  list(APPEND GMNF_SANITIZER_FLAGS -fsanitize=fuzzer-no-link)
endif()

function(gmnf_apply_options target)
  target_compile_options(${target} PRIVATE ${GMNF_WARNINGS})
  if(GMNF_SANITIZE OR GMNF_FUZZ)
    target_compile_options(${target} PRIVATE ${GMNF_SANITIZER_FLAGS})
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

function(gmnf_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  add_library(gmnf_${M_NAME} STATIC ${M_SOURCES})
  # Position-independent: the Python module (a shared object) links these libraries.
  set_target_properties(gmnf_${M_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(gmnf::${M_NAME} ALIAS gmnf_${M_NAME})
  target_include_directories(gmnf_${M_NAME} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(gmnf_${M_NAME} PUBLIC ${M_DEPENDS} PRIVATE ${M_PRIVATE_DEPENDS})
  gmnf_apply_options(gmnf_${M_NAME})
  # Installed as gmnf::<name> of the CMake package (cmake/gmnfConfig.cmake.in).
  set_target_properties(gmnf_${M_NAME} PROPERTIES EXPORT_NAME ${M_NAME})
  install(TARGETS gmnf_${M_NAME} EXPORT gmnfTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development)
endfunction()

# gmnf_use_huge_page_new(target): an executable's large operator-new blocks on
# transparent huge pages (modules/core/src/huge_page_new.cpp). Not in
# sanitizer or fuzz builds, whose runtimes replace operator new themselves.
function(gmnf_use_huge_page_new target)
  if(NOT GMNF_SANITIZE AND NOT GMNF_FUZZ)
    target_link_libraries(${target} PRIVATE gmnf::huge_page_new)
    target_compile_definitions(${target} PRIVATE GMNF_HUGE_PAGE_NEW=1)
  endif()
endfunction()
