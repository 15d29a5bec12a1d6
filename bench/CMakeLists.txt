# Benchmarks (Google Benchmark for kernels). ./fftune.sh bench builds Release and runs them.
add_executable(noilc_bench noilc_bench.cc)
target_link_libraries(noilc_bench PRIVATE fftune_core benchmark::benchmark)
fftune_set_warnings(noilc_bench)

add_executable(noilc_memory noilc_memory.cc)
target_link_libraries(noilc_memory PRIVATE fftune_core)
fftune_set_warnings(noilc_memory)
