# ctest debian_package: cpack -G DEB in the build tree, then the package's
# contents (dpkg-deb -c) and Depends (dpkg-deb -f) are checked.
#   cmake -DBUILD=... -P check_deb.cmake
cmake_minimum_required(VERSION 3.19)
file(GLOB old ${BUILD}/gmnf_*.deb)
if(old)
  file(REMOVE ${old})
endif()
execute_process(COMMAND cpack -G DEB WORKING_DIRECTORY ${BUILD} OUTPUT_VARIABLE out COMMAND_ERROR_IS_FATAL ANY)
file(GLOB deb ${BUILD}/gmnf_*.deb)
if(NOT deb)
  message(FATAL_ERROR "cpack wrote no gmnf_*.deb:\n${out}")
endif()
execute_process(COMMAND dpkg-deb -c ${deb} OUTPUT_VARIABLE contents COMMAND_ERROR_IS_FATAL ANY)
# Library folders: lib/ or Debian's multiarch lib/<triplet>/ (GNUInstallDirs, by prefix).
set(lib "\\./usr/lib/([a-z0-9_-]+/)?")
foreach(path "\\./usr/bin/gmnf" "\\./usr/include/gmnf/filter/guided_filter\\.hpp" "\\./usr/include/gmnf/pcl/pcl\\.hpp"
             "${lib}libgmnf_filter\\.a" "${lib}libgmnf_pcl\\.a" "${lib}cmake/gmnf/gmnfConfig\\.cmake"
             "${lib}cmake/gmnf/gmnfTargets\\.cmake" "\\./usr/share/gmnf/pipelines/demo\\.yaml"
             "\\./usr/share/gmnf/config/scan\\.yaml")
  if(NOT contents MATCHES " ${path}\n")
    message(FATAL_ERROR "${deb} lacks ${path}:\n${contents}")
  endif()
endforeach()
if(PYTHON_MODULE AND NOT contents MATCHES " \\./usr/lib/python3/dist-packages/gmnf[.a-z0-9_-]*\\.so\n")
  message(FATAL_ERROR "${deb} lacks the Python module under /usr/lib/python3/dist-packages:\n${contents}")
endif()
if(contents MATCHES "/build/|CMakeFiles")
  message(FATAL_ERROR "${deb} contains build files:\n${contents}")
endif()
execute_process(COMMAND dpkg-deb -f ${deb} Depends OUTPUT_VARIABLE depends COMMAND_ERROR_IS_FATAL ANY)
message(STATUS "Depends: ${depends}")
# The development packages of the static libraries' dependencies, and the
# run-time libraries of the executable (dpkg-shlibdeps).
foreach(package libpcl-dev libopenmesh-dev libeigen3-dev libflann-dev libyaml-cpp-dev nlohmann-json3-dev
                libyaml-cpp0.7 libstdc\\+\\+6 libgomp1 libopenmesh)
  if(NOT depends MATCHES "(^|, )${package}")
    message(FATAL_ERROR "Depends of ${deb} lacks ${package}: ${depends}")
  endif()
endforeach()
message(STATUS "debian_package: ok (${deb})")
