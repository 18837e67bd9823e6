# Installation and CMake package of the engine libraries.
#
# Included at the end of the top-level CMakeLists.txt, after every module
# directory has defined its targets (CMake >= 3.13 installs targets defined in
# other directories), so the module CMakeLists stay about building only.
#
# Layout under CMAKE_INSTALL_PREFIX:
#   lib/libbalins_<module>.a (or .so with -DBUILD_SHARED_LIBS=ON)
#   include/balins/<module>/*.h        consumers write #include "solver/lie.h"
#   lib/cmake/balins/balinsConfig.cmake, balinsConfigVersion.cmake,
#   balinsTargets.cmake (+ FindCHOLMOD.cmake when CHOLMOD is on)
# Imported targets: balins::solver, balins::imu, balins::lidar, balins::core,
# with BALINS_WITH_YAML balins::config, balins::sensor_setup and
# balins::core_yaml, and with the tools balins::bag (include/balins/tools/bag/,
# the ROS1 bag reader and message decoders). Their INTERFACE include
# directory is <prefix>/include/balins, so the in-tree include style
# ("solver/lie.h") works unchanged in a consumer.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BALINS_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/balins" CACHE STRING
    "Where balinsConfig.cmake is installed, relative to the prefix")
set(BALINS_INSTALL_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}/balins")

# module directory -> library target -> exported name (balins::<name>)
set(_balins_modules solver imu lidar core)
set(_balins_installed_targets "")
set(_balins_installed_names "")
foreach(_module IN LISTS _balins_modules)
  if(TARGET balins_${_module})
    list(APPEND _balins_installed_targets balins_${_module})
    list(APPEND _balins_installed_names ${_module})
    set_target_properties(balins_${_module} PROPERTIES EXPORT_NAME ${_module})
    # The module CMakeLists give only the build-tree include dir (the repo
    # root); the installed one is added here.
    target_include_directories(balins_${_module} PUBLIC
      $<INSTALL_INTERFACE:${BALINS_INSTALL_INCLUDEDIR}>)
    # core/config/ belongs to balins_config and core/estimator_config.h to
    # balins_core_yaml (below): without yaml-cpp they are not installed.
    set(_balins_yaml_only PATTERN "config" EXCLUDE)
    if(NOT TARGET balins_core_yaml)
      list(APPEND _balins_yaml_only PATTERN "estimator_config.h" EXCLUDE)
    endif()
    install(DIRECTORY "${PROJECT_SOURCE_DIR}/${_module}/"
      DESTINATION "${BALINS_INSTALL_INCLUDEDIR}/${_module}"
      FILES_MATCHING PATTERN "*.h" ${_balins_yaml_only})
  endif()
endforeach()
# The YAML side (only with BALINS_WITH_YAML): balins::config, the strict
# reader (core/config/), balins::sensor_setup (core/config/sensor_setup.h) and
# balins::core_yaml, EstimatorOptions <-> YAML.
foreach(_yaml_target config sensor_setup core_yaml)
  if(TARGET balins_${_yaml_target})
    list(APPEND _balins_installed_targets balins_${_yaml_target})
    list(APPEND _balins_installed_names ${_yaml_target})
    set_target_properties(balins_${_yaml_target} PROPERTIES EXPORT_NAME ${_yaml_target})
    target_include_directories(balins_${_yaml_target} PUBLIC
      $<INSTALL_INTERFACE:${BALINS_INSTALL_INCLUDEDIR}>)
  endif()
endforeach()
# The ROS1 bag reader and decoders (tools/bag), an optional component: built
# with the tools (it needs libbz2 and liblz4), absent from the minimal
# configuration, whose package then has no balins::bag.
if(TARGET balins_bag)
  list(APPEND _balins_installed_targets balins_bag)
  list(APPEND _balins_installed_names bag)
  set_target_properties(balins_bag PROPERTIES EXPORT_NAME bag)
  set_target_properties(balins_lz4 PROPERTIES EXPORT_NAME internal_lz4)
  target_include_directories(balins_bag PUBLIC $<INSTALL_INTERFACE:${BALINS_INSTALL_INCLUDEDIR}>)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/tools/bag/"
    DESTINATION "${BALINS_INSTALL_INCLUDEDIR}/tools/bag"
    FILES_MATCHING PATTERN "*.h")
  install(TARGETS balins_lz4 EXPORT balinsTargets)
endif()
if(TARGET balins_config)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/core/config/"
    DESTINATION "${BALINS_INSTALL_INCLUDEDIR}/core/config"
    FILES_MATCHING PATTERN "*.h")
endif()

# Every library that `cmake --install` copies, as one target, so that an
# install can be prepared without building the tools and tests
# (tests/embedded_checks.sh).
add_custom_target(balins_installed_libraries)
add_dependencies(balins_installed_libraries ${_balins_installed_targets})

# balins_warnings is linked PRIVATE into every library; for a static library
# CMake still records private link dependencies ($<LINK_ONLY:...>), so the
# target must be part of the export. Its -Wall -Wextra are BUILD_INTERFACE
# only (top-level CMakeLists.txt): installed, it is an empty target.
set_target_properties(balins_warnings PROPERTIES EXPORT_NAME internal_warnings)

install(TARGETS ${_balins_installed_targets} balins_warnings
  EXPORT balinsTargets
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(EXPORT balinsTargets
  NAMESPACE balins::
  FILE balinsTargets.cmake
  DESTINATION "${BALINS_INSTALL_CMAKEDIR}")

# Values the package config needs to find the same dependencies again.
set(BALINS_PACKAGE_COMPONENTS "${_balins_installed_names}")
if(TARGET balins_bag)
  set(BALINS_PACKAGE_WITH_BAG ON)
else()
  set(BALINS_PACKAGE_WITH_BAG OFF)
endif()
configure_package_config_file(
  "${CMAKE_CURRENT_LIST_DIR}/balinsConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/balinsConfig.cmake"
  INSTALL_DESTINATION "${BALINS_INSTALL_CMAKEDIR}")
# 0.x: minor versions may break the API, so only the same minor is compatible.
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/balinsConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion)
set(_balins_config_files
  "${PROJECT_BINARY_DIR}/balinsConfig.cmake"
  "${PROJECT_BINARY_DIR}/balinsConfigVersion.cmake")
if(BALINS_WITH_CHOLMOD)
  list(APPEND _balins_config_files "${PROJECT_SOURCE_DIR}/cmake/FindCHOLMOD.cmake")
endif()
install(FILES ${_balins_config_files} DESTINATION "${BALINS_INSTALL_CMAKEDIR}")

# For the configure summary.
set(BALINS_INSTALLED_LIBRARIES "${_balins_installed_names}")
