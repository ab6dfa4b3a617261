# CSV reading of calibration runs: no gRPC, shared by the CLI and the tests.
add_library(luxpose_run_csv csv.cc run_csv.cc frame_manifest.cc)
target_link_libraries(luxpose_run_csv PUBLIC luxpose_model)

# The client library: typed calls over one channel, and JSON forms for the CLI.
add_library(luxpose_client client.cc json_output.cc)
target_link_libraries(luxpose_client PUBLIC luxpose_proto luxpose_run_csv nlohmann_json::nlohmann_json)

add_executable(luxposectl luxposectl.cc)
target_link_libraries(luxposectl PRIVATE luxpose_client luxpose_vision CLI11::CLI11)
