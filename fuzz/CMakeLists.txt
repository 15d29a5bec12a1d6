# libFuzzer targets (issue 9; docs/reliability.md "Fuzzing"), built with -DFFTUNE_FUZZ=ON (Clang
# only; the sanitizers come with it). Each target compiles only the server sources its parser
# needs, against the part of core they reach (fftune_fuzz_core) instrumented for coverage: libraries with
# -fsanitize=fuzzer-no-link,address,undefined, the executables with -fsanitize=fuzzer,address,undefined
# (address and undefined from the top-level FFTUNE_SANITIZE flags).
#
# ctest runs each CI target for FFTUNE_FUZZ_SECONDS (label fuzz; fuzz/run_fuzzer.sh): a finding
# fails the test and leaves the input in <build>/fuzz/<target>/artifacts/.

set(FFTUNE_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzzer runs in its ctest test (label fuzz)")
# One fixed seed for the ctest runs: a machine slower than the last one runs a prefix of the same
# input sequence, so CI does not fail on a finding nobody can reproduce. ./fftune.sh fuzz runs
# with random seeds to explore.
set(FFTUNE_FUZZ_SEED 1 CACHE STRING "libFuzzer -seed of the ctest runs (label fuzz)")

# The part of core the parsers reach: models and their conversions (lti/), signals, metrics, the
# presets and common/. Not the tuning procedures (ff/, ilc/, inversion/, stage/, trajectory/): no
# fuzzer calls them, and compiled under ASan they were 60 % of this build's CPU time (350 s of the
# CI's wall clock for the whole fuzz build, 2026-12-21). A parser that starts calling into them
# fails to link here, and the directory joins the list.
set(fuzz_core_dirs common lti signal metrics presets)
set(fuzz_core_sources "")
foreach(dir ${fuzz_core_dirs})
  file(GLOB dir_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/${dir}/*.cc)
  list(APPEND fuzz_core_sources ${dir_sources})
endforeach()
add_library(fftune_fuzz_core STATIC ${fuzz_core_sources})
target_include_directories(fftune_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fftune_fuzz_core PUBLIC Eigen3::Eigen)
target_compile_options(fftune_fuzz_core PRIVATE -fsanitize=fuzzer-no-link)
fftune_set_warnings(fftune_fuzz_core)
fftune_precompile(fftune_fuzz_core Eigen/Dense vector string cmath algorithm optional stdexcept)

find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZ_MATIO REQUIRED IMPORTED_TARGET matio)
find_package(spdlog REQUIRED)

set(server ${PROJECT_SOURCE_DIR}/server)
# JSON model and CSV trial parsers, the router and the request values, the problem envelope.
add_library(fftune_fuzz_server STATIC
            ${server}/json/json_util.cc ${server}/json/model_json.cc ${server}/json/trial_json.cc
            ${server}/http/problem.cc ${server}/http/request.cc ${server}/http/router.cc ${server}/http/utf8.cc)
target_link_libraries(fftune_fuzz_server PUBLIC fftune_fuzz_core nlohmann_json::nlohmann_json spdlog::spdlog)
# The in-process .mat reader (MatReader); not the child process around it (mat_child.cc).
add_library(fftune_fuzz_mat STATIC ${server}/io/mat_file.cc ${server}/io/mat_reader.cc)
target_link_libraries(fftune_fuzz_mat PUBLIC fftune_fuzz_core spdlog::spdlog PkgConfig::FUZZ_MATIO)
foreach(lib fftune_fuzz_server fftune_fuzz_mat)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  fftune_set_warnings(${lib})
endforeach()

add_custom_target(fuzzers)

# fftune_fuzzer(NAME SOURCE [CI] LIBS…): the executable fuzz_NAME; with CI also its bounded run
# as the ctest test fuzz.NAME on fuzz/corpus/NAME with fuzz/dict/NAME.dict when there is one.
function(fftune_fuzzer name source)
  cmake_parse_arguments(arg "CI" "" "LIBS;DEFINES;CORPUS" ${ARGN})
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${arg_LIBS})
  target_compile_definitions(fuzz_${name} PRIVATE ${arg_DEFINES})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  fftune_set_warnings(fuzz_${name})
  add_dependencies(fuzzers fuzz_${name})
  if(arg_CI)
    add_test(NAME fuzz.${name}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}> ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${arg_CORPUS}
                     ${CMAKE_CURRENT_BINARY_DIR}/${name} ${FFTUNE_FUZZ_SECONDS} -seed=${FFTUNE_FUZZ_SEED})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
  endif()
endfunction()

fftune_fuzzer(model_json model_json_fuzz.cc CI LIBS fftune_fuzz_server CORPUS model_json)
fftune_fuzzer(trial_csv trial_csv_fuzz.cc CI LIBS fftune_fuzz_server CORPUS trial_csv)
fftune_fuzzer(router router_fuzz.cc CI LIBS fftune_fuzz_server CORPUS router)
fftune_fuzzer(mat mat_fuzz.cc CI LIBS fftune_fuzz_mat CORPUS mat)
# HDF5's findings, isolated by the daemon's child process: ./fftune.sh fuzz runs it, CI does not.
fftune_fuzzer(mat_v73 mat_fuzz.cc LIBS fftune_fuzz_mat DEFINES FFTUNE_FUZZ_MAT_V73 CORPUS mat)

# Writes fuzz/corpus/mat/ (see the file); not a fuzzer.
add_executable(fuzz_make_mat_seeds make_mat_seeds.cc)
target_link_libraries(fuzz_make_mat_seeds PRIVATE PkgConfig::FUZZ_MATIO)
fftune_set_warnings(fuzz_make_mat_seeds)
