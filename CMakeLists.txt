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
find_path(STB_INCLUDE_DIR stb/stb_image.h REQUIRED)

# One library. Each module keeps its public headers in <module>/include/riskplan/<module>/
# and its sources in <module>/src/, so users and the tree both include <riskplan/<module>/x.h>.
set(RISKPLAN_MODULES core gp factors optim sim)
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
target_include_directories(riskplan PUBLIC $<INSTALL_INTERFACE:include>)
target_include_directories(riskplan PRIVATE ${STB_INCLUDE_DIR})
# OMPL types appear in the BIT* objective's public header.
target_include_directories(riskplan SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_compile_options(riskplan PRIVATE -Wall -Wextra)
target_compile_definitions(riskplan PRIVATE RISKPLAN_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(riskplan
  PUBLIC Eigen3::Eigen Ceres::ceres ${OMPL_LIBRARIES}
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

add_subdirectory(apps)

if(RISKPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RISKPLAN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
