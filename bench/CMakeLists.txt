# Benchmarks (Google Benchmark for kernels). ./fftune.sh bench builds Release and runs them.
add_executable(noilc_bench noilc_bench.cc)
target_link_libraries(noilc_bench PRIVATE fftune_core benchmark::benchmark)
fftune_set_warnings(noilc_bench)

add_executable(noilc_memory noilc_memory.cc)
target_link_libraries(noilc_memory PRIVATE fftune_core)
fftune_set_warnings(noilc_memory)

add_executable(deltaf_bench deltaf_bench.cc)
find_package(Threads REQUIRED)
target_link_libraries(deltaf_bench PRIVATE fftune_core benchmark::benchmark Threads::Threads)
fftune_set_warnings(deltaf_bench)

add_executable(mdi_bench mdi_bench.cc)
target_link_libraries(mdi_bench PRIVATE fftune_core benchmark::benchmark)
fftune_set_warnings(mdi_bench)

# The ΔF search side by side with its oracle and the numpy/scipy peer (bench/peers/), one table.
add_executable(deltaf_peer deltaf_peer.cc)
target_link_libraries(deltaf_peer PRIVATE fftune_core nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(deltaf_peer PRIVATE FFTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fftune_set_warnings(deltaf_peer)

# Filtering, stable inversion and the Wigner–Ville distribution at N = 10³ … 10⁶.
add_executable(kernels_bench kernels_bench.cc)
target_link_libraries(kernels_bench PRIVATE fftune_core benchmark::benchmark)
fftune_set_warnings(kernels_bench)

# Time and peak memory of every kernel against N (10³ … 10⁶), fitted exponents, and the two
# log–log plots of docs/performance.md drawn with fftune's plotting module.
add_executable(scaling scaling.cc)
target_link_libraries(scaling PRIVATE fftune_core fftune_web)
target_compile_definitions(scaling PRIVATE FFTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fftune_set_warnings(scaling)

# Filtering, stable inversion and norm-optimal ILC side by side with the GNU Octave peers (bench/peers/).
add_executable(kernels_peer kernels_peer.cc)
target_link_libraries(kernels_peer PRIVATE fftune_core nlohmann_json::nlohmann_json)
target_compile_definitions(kernels_peer PRIVATE FFTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fftune_set_warnings(kernels_peer)

# The generated plant family of issue 18 (tests/core/plant_family/) at ≥ 1000 loops: the success
# rate per algorithm and every failure with its reason (docs/reproductions.md).
add_executable(plant_family_bench plant_family_bench.cc ${PROJECT_SOURCE_DIR}/tests/core/plant_family/plant_family.cc)
target_link_libraries(plant_family_bench PRIVATE fftune_core nlohmann_json::nlohmann_json)
fftune_set_warnings(plant_family_bench)
