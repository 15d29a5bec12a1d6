# fftune_add_suites(TARGET LABEL): one CTest test per GoogleTest suite of TARGET, named
# TARGET.SUITE, running `TARGET --gtest_filter=SUITE.*` (and labelled LABEL).
#
# gtest_discover_tests makes one CTest test — one process — per test, so a suite's
# SetUpTestSuite fixture (a daemon with its axes, a pipeline run, a PostgreSQL schema) was built
# once per test: 1 000 processes, 25–29 min of CI on 2 cores (issue 20). Here a suite is one
# process and its fixture is built once. The suites are listed after every build of TARGET
# (TARGET --gtest_list_tests, cmake/gtest_suites_list.cmake) into a file CTest includes, as
# gtest_discover_tests does with its own.
function(fftune_add_suites target label)
  set(list_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites_include.cmake")
  add_custom_command(
    TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${target}> -DTARGET=${target} -DLABEL=${label}
            -DWORKING_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR} -DOUTPUT=${list_file}
            -P ${PROJECT_SOURCE_DIR}/cmake/gtest_suites_list.cmake
    BYPRODUCTS ${list_file}
    VERBATIM)
  file(WRITE ${include_file}
       "if(EXISTS \"${list_file}\")\n  include(\"${list_file}\")\nelse()\n  add_test(${target}_NOT_BUILT ${target}_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
endfunction()
