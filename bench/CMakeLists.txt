# Benchmarks (Google Benchmark). Populated by the performance issue.
