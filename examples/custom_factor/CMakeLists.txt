# A separate CMake project that uses an installed riskplan:
#   cmake --install <riskplan build> --prefix <prefix>
#   cmake -S examples/custom_factor -B <dir> -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build <dir> && <dir>/custom_factor
cmake_minimum_required(VERSION 3.16)
project(riskplan_custom_factor LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# Finds Eigen, Ceres and OMPL (and, for the static library, yaml-cpp and nlohmann_json) itself.
find_package(riskplan 0.1 REQUIRED)

add_executable(custom_factor main.cpp)
target_compile_options(custom_factor PRIVATE -Wall -Wextra)
target_link_libraries(custom_factor PRIVATE riskplan::riskplan)
target_compile_definitions(custom_factor PRIVATE
  RISKPLAN_DATA_DIR="${riskplan_DATA_DIR}"
  RISKPLAN_PLOT_SCRIPT="${riskplan_PLOT_SCRIPT}"
  COMPARE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/compare_paths.py")
