# CSV reading of calibration runs: no gRPC, shared by the CLI and the tests.
add_library(luxpose_run_csv run_csv.cc)
target_link_libraries(luxpose_run_csv PUBLIC luxpose_model)
