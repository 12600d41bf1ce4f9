cmake_minimum_required(VERSION 3.16)
project(riskplan VERSION 0.1.0 LANGUAGES CXX)

# Release unless the user asks otherwise: planning code is numeric and slow in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RISKPLAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RISKPLAN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RISKPLAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RISKPLAN_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang; implies the sanitizers)" OFF)
option(RISKPLAN_BUILD_PYTHON "Build the riskplan Python module (pybind11, python/)" ON)
if(RISKPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RISKPLAN_FUZZ=ON needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(RISKPLAN_SANITIZE ON)
  # Coverage instrumentation for the whole library; the fuzzer's main is linked per target.
  add_compile_options(-fsanitize=fuzzer-no-link -O1 -gline-tables-only)
endif()

if(RISKPLAN_SANITIZE)
  # -fno-sanitize-recover makes every UBSan report fatal, so CI fails on any report.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # ASan makes Eigen assume malloc is not 16-byte aligned and pad its allocations, while the
  # prebuilt libceres does not: an Eigen object allocated in Ceres and freed here would then be
  # freed at the wrong address. glibc's malloc is aligned, so tell Eigen so.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ompl REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/riskplanOmplTarget.cmake)  # riskplan::ompl
find_path(STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
include(GNUInstallDirs)

# One library. Each module keeps its public headers in <module>/include/riskplan/<module>/
# and its sources in <module>/src/, so users and the tree both include <riskplan/<module>/x.h>.
set(RISKPLAN_MODULES core gp factors optim sim scenario eval)
set(RISKPLAN_SOURCES "")
foreach(module IN LISTS RISKPLAN_MODULES)
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/src/*.cpp)
  list(APPEND RISKPLAN_SOURCES ${module_sources})
endforeach()

add_library(riskplan ${RISKPLAN_SOURCES})
add_library(riskplan::riskplan ALIAS riskplan)
foreach(module IN LISTS RISKPLAN_MODULES)
  target_include_directories(riskplan PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${module}/include>)
endforeach()
target_include_directories(riskplan PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(riskplan PRIVATE ${STB_INCLUDE_DIR})
target_compile_options(riskplan PRIVATE -Wall -Wextra)
target_compile_definitions(riskplan PRIVATE RISKPLAN_VERSION_STRING="${PROJECT_VERSION}")
# OMPL stays out of the public headers (forward declarations only); it is linked publicly so
# that a static libriskplan brings it into the user's link.
target_link_libraries(riskplan
  PUBLIC Eigen3::Eigen Ceres::ceres riskplan::ompl
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
set_target_properties(riskplan PROPERTIES EXPORT_NAME riskplan VERSION ${PROJECT_VERSION}
                                          SOVERSION ${PROJECT_VERSION_MAJOR})

add_subdirectory(apps)
if(RISKPLAN_FUZZ)
  add_subdirectory(fuzz)
endif()

if(RISKPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RISKPLAN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
# The Python module links the library into an extension; under ASan that extension would need
# the sanitizer runtime LD_PRELOADed into python3, so the sanitizer and fuzz builds skip it.
if(RISKPLAN_BUILD_PYTHON AND (RISKPLAN_SANITIZE OR RISKPLAN_FUZZ))
  message(STATUS "riskplan: Python module not built (RISKPLAN_SANITIZE/RISKPLAN_FUZZ is ON)")
elseif(RISKPLAN_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Install: headers, library, CLI, plotting scripts, shipped data and a relocatable package
# config, so that find_package(riskplan) in another project gives riskplan::riskplan.
#   <prefix>/include/riskplan/<module>/*.h        every module's public headers, merged
#   <prefix>/lib/libriskplan.{a,so}                static unless BUILD_SHARED_LIBS
#   <prefix>/bin/riskplan                          the CLI (finds ../share/riskplan/*.py)
#   <prefix>/share/riskplan/{plot_run.py, ...}     apps/*.py
#   <prefix>/share/riskplan/data/{scenarios,maps,campaigns}
#   <prefix>/lib/cmake/riskplan/                   riskplanConfig.cmake, version, targets
include(CMakePackageConfigHelpers)
set(RISKPLAN_INSTALL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/riskplan)
set(RISKPLAN_INSTALL_SHARE_DIR ${CMAKE_INSTALL_DATADIR}/riskplan)
set(RISKPLAN_INSTALL_DATA_DIR ${RISKPLAN_INSTALL_SHARE_DIR}/data)
set(RISKPLAN_INSTALL_BIN_DIR ${CMAKE_INSTALL_BINDIR})
get_target_property(riskplan_type riskplan TYPE)
if(riskplan_type STREQUAL "STATIC_LIBRARY")
  set(RISKPLAN_STATIC TRUE)
else()
  set(RISKPLAN_STATIC FALSE)
endif()

foreach(module IN LISTS RISKPLAN_MODULES)
  install(DIRECTORY ${module}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.h")
endforeach()
# A shared libriskplan and the CLI find the installed library through a relative RPATH, and
# Ceres/OMPL through the linker's default paths (Debian: /usr/lib/<triplet>).
file(RELATIVE_PATH riskplan_bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(riskplan_cli PROPERTIES INSTALL_RPATH "$ORIGIN/${riskplan_bin_to_lib}")
install(TARGETS riskplan riskplan_cli EXPORT riskplanTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${RISKPLAN_INSTALL_BIN_DIR})
file(GLOB riskplan_app_scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.py)
install(PROGRAMS ${riskplan_app_scripts} DESTINATION ${RISKPLAN_INSTALL_SHARE_DIR})
foreach(data_dir scenarios maps campaigns)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/data/${data_dir})
    install(DIRECTORY data/${data_dir} DESTINATION ${RISKPLAN_INSTALL_DATA_DIR})
  endif()
endforeach()

set_target_properties(riskplan_cli PROPERTIES EXPORT_NAME cli)
install(EXPORT riskplanTargets NAMESPACE riskplan:: DESTINATION ${RISKPLAN_INSTALL_CMAKE_DIR})
configure_package_config_file(cmake/riskplanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/riskplanConfig.cmake
  INSTALL_DESTINATION ${RISKPLAN_INSTALL_CMAKE_DIR}
  PATH_VARS RISKPLAN_INSTALL_DATA_DIR RISKPLAN_INSTALL_SHARE_DIR RISKPLAN_INSTALL_BIN_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/riskplanConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/riskplanConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/riskplanConfigVersion.cmake
              cmake/riskplanOmplTarget.cmake
        DESTINATION ${RISKPLAN_INSTALL_CMAKE_DIR})
install(FILES LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
