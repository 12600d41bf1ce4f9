find_package(GTest REQUIRED)
include(GoogleTest)

# tests/<module>/ mirrors the module tree (tests/support: shared test helpers, tests/data:
# fixtures). One executable per test_*.cpp, so a failing unit is easy to rerun on its own.
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source IN LISTS test_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(${name} PRIVATE riskplan::riskplan riskplan_commands yaml-cpp nlohmann_json::nlohmann_json
                        GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    RISKPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RISKPLAN_CLI="$<TARGET_FILE:riskplan_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The plotting script, on a synthetic run directory (no C++ involved).
add_test(NAME plot_run COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/apps/test_plot_run.py)
set_tests_properties(plot_run PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# Includes point down core -> gp -> factors -> optim -> sim -> scenario -> eval -> apps (docs/architecture.md).
add_test(NAME include_order
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_includes.py ${PROJECT_SOURCE_DIR})

# The "load, run, print" program of docs/architecture.md, extracted from the document at
# configure time, so the snippet users copy is the one that compiles and runs.
file(READ ${PROJECT_SOURCE_DIR}/docs/architecture.md architecture_doc)
string(REGEX MATCH "<!-- snippet: load_run_print -->\n```cpp\n(.*)\n```\n\nLink it" snippet_match
       "${architecture_doc}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "docs/architecture.md: the load_run_print snippet is missing")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/docs_snippet_load_run_print.cpp "${CMAKE_MATCH_1}\n")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/docs/architecture.md)
add_executable(docs_snippet_load_run_print
               ${CMAKE_CURRENT_BINARY_DIR}/docs_snippet_load_run_print.cpp)
target_link_libraries(docs_snippet_load_run_print PRIVATE riskplan::riskplan)
add_test(NAME docs_snippet_load_run_print
         COMMAND docs_snippet_load_run_print ${PROJECT_SOURCE_DIR}/data/scenarios/source_on_line.yaml)
# Its exit status is the outcome: 0 only for goal reached, no collision and max g ≤ α.
set_tests_properties(docs_snippet_load_run_print PROPERTIES TIMEOUT 300)

# The C++ fragments the docs show (not whole programs), compiled against the public headers:
# a fragment that stops compiling fails the build (tests/docs/extract_cpp_fragments.py).
file(GLOB docs_markdown CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/README.md ${docs_markdown})
execute_process(
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/docs/extract_cpp_fragments.py
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/docs_fragments.cpp
  RESULT_VARIABLE docs_fragments_result)
if(NOT docs_fragments_result EQUAL 0)
  message(FATAL_ERROR "tests/docs/extract_cpp_fragments.py failed")
endif()
add_library(docs_fragments OBJECT ${CMAKE_CURRENT_BINARY_DIR}/docs_fragments.cpp)
target_link_libraries(docs_fragments PRIVATE riskplan::riskplan)

# Every command and example of README.md and docs/*.md, run as written from a scratch copy of
# the tree (tests/docs/run_doc_examples.py says what counts and the two adjustments). Release
# only: under the sanitizers the documented runs take too long, and the commands are the same.
if(NOT RISKPLAN_SANITIZE)
  add_test(NAME docs_examples
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/docs/run_doc_examples.py
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(docs_examples PROPERTIES TIMEOUT 1800)
endif()
