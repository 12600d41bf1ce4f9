find_package(CLI11 REQUIRED)
# The subcommands (validate, replay, campaign) as functions, for the CLI and for tests that run
# them in-process; not installed: the library's API is the modules' headers.
add_library(riskplan_commands STATIC commands.cpp)
target_include_directories(riskplan_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(riskplan_commands PRIVATE -Wall -Wextra)
target_link_libraries(riskplan_commands PUBLIC riskplan::riskplan
                      PRIVATE nlohmann_json::nlohmann_json)
add_executable(riskplan_cli riskplan_main.cpp)
set_target_properties(riskplan_cli PROPERTIES OUTPUT_NAME riskplan)
target_compile_options(riskplan_cli PRIVATE -Wall -Wextra)
target_link_libraries(riskplan_cli PRIVATE riskplan_commands CLI11::CLI11)
target_compile_definitions(riskplan_cli PRIVATE RISKPLAN_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_run.py")
# The installed CLI looks for its scripts in <bindir>/${RISKPLAN_SHARE_FROM_BINDIR} first (see
# riskplan_main.cpp), so an install prefix can be moved; a build-tree binary finds none there.
file(RELATIVE_PATH riskplan_share_from_bindir ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/riskplan)
target_compile_definitions(riskplan_cli PRIVATE
  RISKPLAN_SHARE_FROM_BINDIR="${riskplan_share_from_bindir}")
