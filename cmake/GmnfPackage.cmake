# Installation and packaging (included after every module and the CLI):
#   cmake --install build --prefix P   headers, static libraries, the gmnf
#                                      executable, share/gmnf/{pipelines,config,samples}
#                                      and the CMake package gmnf (find_package(gmnf CONFIG))
#   cd build && cpack -G DEB           a Debian package of the same files
include(CMakePackageConfigHelpers)

install(TARGETS gmnf RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
# `gmnf run` finds these beside its executable (../share/gmnf, see modules/cli/src/data_dir.cpp).
install(DIRECTORY pipelines config samples DESTINATION ${CMAKE_INSTALL_DATADIR}/gmnf COMPONENT runtime
  PATTERN "__pycache__" EXCLUDE PATTERN "*.pyc" EXCLUDE PATTERN ".snakemake" EXCLUDE)

set(GMNF_CMAKE_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gmnf)
install(EXPORT gmnfTargets NAMESPACE gmnf:: FILE gmnfTargets.cmake
  DESTINATION ${GMNF_CMAKE_PACKAGE_DIR} COMPONENT development)
configure_package_config_file(cmake/gmnfConfig.cmake.in ${PROJECT_BINARY_DIR}/gmnfConfig.cmake
  INSTALL_DESTINATION ${GMNF_CMAKE_PACKAGE_DIR}
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gmnfConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gmnfConfig.cmake ${PROJECT_BINARY_DIR}/gmnfConfigVersion.cmake
  DESTINATION ${GMNF_CMAKE_PACKAGE_DIR} COMPONENT development)

# One Debian package with everything: the executable's shared libraries come
# from dpkg-shlibdeps; the static libraries and the CMake package need the
# development packages of their dependencies (the list of scripts/setup).
set(CPACK_PACKAGE_NAME gmnf)
set(CPACK_PACKAGE_VENDOR "gmnf")
set(CPACK_PACKAGE_CONTACT "gmnf maintainers <gmnf@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(GMNF_DEBIAN_DEVELOPMENT_DEPENDS
  libpcl-dev libopenmesh-dev libeigen3-dev libflann-dev liblz4-dev libyaml-cpp-dev nlohmann-json3-dev libpng-dev)
if(GMNF_PYTHON)
  list(APPEND GMNF_DEBIAN_DEVELOPMENT_DEPENDS python3 python3-numpy)
endif()
string(REPLACE ";" ", " CPACK_DEBIAN_PACKAGE_DEPENDS "${GMNF_DEBIAN_DEVELOPMENT_DEPENDS}")
set(CPACK_GENERATOR DEB)
include(CPack)
