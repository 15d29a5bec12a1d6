# Warnings as errors for the project's own code only. Third-party headers
# (Eigen, httplib, OpenCV, ...) are included as SYSTEM so their warnings do not count.
function(fftune_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror
    -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
    -Wdouble-promotion -Wimplicit-fallthrough
    # GCC 12 false positives in inlined library code: -Wrestrict inside std::string operator+
    # (GCC bug 105329) and -Wuse-after-free inside Eigen's aligned realloc (Memory.h); with
    # precompiled headers (cmake/build_speed.cmake) GCC no longer treats the std headers as system
    # headers, and its middle-end -Wstringop-overflow / -Warray-bounds / -Wstringop-overread false
    # positives in std::string's inlined copies surface too. ASan/UBSan check what these would.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict -Wno-use-after-free -Wno-stringop-overflow -Wno-array-bounds -Wno-stringop-overread>)
endfunction()
