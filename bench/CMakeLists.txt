# Benchmarks: figures printed and written as JSON by scripts/bench, never asserted.
find_package(benchmark REQUIRED)
add_executable(luxpose-bench-frames frame_bench.cc)
target_link_libraries(luxpose-bench-frames PRIVATE luxpose_rig benchmark::benchmark)

# The RPC load generator (callback API), run against a real server.
add_executable(luxpose-loadgen loadgen.cc fleet_load.cc)
target_link_libraries(luxpose-loadgen PRIVATE luxpose_client CLI11::CLI11)

add_library(luxpose_bench_synthetic synthetic.cc)
target_link_libraries(luxpose_bench_synthetic PUBLIC luxpose_model)
target_link_libraries(luxpose-loadgen PRIVATE luxpose_bench_synthetic)

# Model math and storage, in process.
add_executable(luxpose-bench-model model_bench.cc)
target_link_libraries(luxpose-bench-model PRIVATE luxpose_bench_synthetic luxpose_storage
                                                  benchmark::benchmark)


# Detectors against their peers (bare ArUco, ArUco subpixel, libapriltag) on rig frames.
add_executable(luxpose-bench-peers peer_bench.cc)
target_link_libraries(luxpose-bench-peers PRIVATE luxpose_rig CLI11::CLI11 apriltag::apriltag
                                                  nlohmann_json::nlohmann_json)
