# libFuzzer targets for the loaders that read user files (docs/robustness.md).
#
# The scenario and map targets link a library of core/, gp/ and scenario/'s loaders alone, which
# is what those loaders use: building all of riskplan with clang, ASan and coverage takes far
# longer than fuzzing it. The campaign loader needs eval/ and links the whole library.
file(GLOB fuzz_loader_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/src/*.cpp
     ${PROJECT_SOURCE_DIR}/gp/src/*.cpp ${PROJECT_SOURCE_DIR}/scenario/src/*.cpp)
# The runner drives the planners (optim, sim); the loaders do not need it.
list(FILTER fuzz_loader_sources EXCLUDE REGEX "scenario_runner\\.cpp$")
add_library(riskplan_fuzz_loaders STATIC ${fuzz_loader_sources})
target_include_directories(riskplan_fuzz_loaders PUBLIC ${PROJECT_SOURCE_DIR}/core/include
                           ${PROJECT_SOURCE_DIR}/gp/include ${PROJECT_SOURCE_DIR}/factors/include
                           ${PROJECT_SOURCE_DIR}/optim/include
                           ${PROJECT_SOURCE_DIR}/scenario/include PRIVATE ${STB_INCLUDE_DIR})
target_compile_definitions(riskplan_fuzz_loaders PRIVATE
                           RISKPLAN_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(riskplan_fuzz_loaders PUBLIC Eigen3::Eigen Ceres::ceres
                      PRIVATE yaml-cpp)

foreach(target fuzz_scenario fuzz_campaign fuzz_map)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(target STREQUAL "fuzz_campaign")
    target_link_libraries(${target} PRIVATE riskplan::riskplan)
  else()
    target_link_libraries(${target} PRIVATE riskplan_fuzz_loaders)
  endif()
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE RISKPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
