# Build time on a 2-core CI machine. Two measures, both without changing what the shipped code
# computes:
#  - precompiled headers for the heavy third-party headers each target includes everywhere
#    (nlohmann/json, cpp-httplib, spdlog, Eigen, GoogleTest, OpenCV, libpqxx: 1.5–4 s of parsing
#    each, per translation unit, before any code of ours is compiled);
#  - test code at -O1 instead of Release's -O3: the tests drive the libraries (built -O3 like the
#    daemon) and the daemon binary; their own code needs no vectorized inlining, and -O3 on
#    GoogleTest-heavy files costs twice the compile time of -O1.
# Eigen comes first in every list: glibc's <resolv.h> (through cpp-httplib) defines a macro _res
# that Eigen uses as a parameter name.
# FFTUNE_PCH=OFF builds without precompiled headers (e.g. to check that every file includes what
# it uses).
option(FFTUNE_PCH "Precompile the heavy third-party headers" ON)

# fftune_precompile(TARGET HEADER…): HEADERs (angle-bracket names) precompiled for TARGET.
function(fftune_precompile target)
  if(FFTUNE_PCH)
    list(TRANSFORM ARGN PREPEND "<")
    list(TRANSFORM ARGN APPEND ">")
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# fftune_test_target(TARGET HEADER…): warnings as errors, -O1 in optimized builds, HEADERs
# precompiled (GoogleTest always).
function(fftune_test_target target)
  fftune_set_warnings(${target})
  if(NOT FFTUNE_SANITIZE)
    # GCC 12 at -O1 reports maybe-uninitialized inside Eigen's inlined copies (false positives
    # the -O3 library code does not trigger); the sanitizer build checks the tests' memory.
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1 $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>>)
  endif()
  fftune_precompile(${target} gtest/gtest.h ${ARGN})
endfunction()
