# Benchmarks: figures printed, never asserted (run them by hand; see the README).
find_package(benchmark REQUIRED)
add_executable(luxpose-bench-frames frame_bench.cc)
target_link_libraries(luxpose-bench-frames PRIVATE luxpose_rig benchmark::benchmark)
