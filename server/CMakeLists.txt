add_subdirectory(vision)

# Wire forms of samples and measurements: generated messages and the model, no server.
add_library(luxpose_sample_proto sample_proto.cc)
target_link_libraries(luxpose_sample_proto PUBLIC luxpose_proto luxpose_model)

# The service: engine (domain operations), model manager, and the thin gRPC layer.
add_library(luxpose_server_lib auth.cc gate.cc engine.cc engine_frames.cc run_upload.cc model_events.cc model_manager.cc convert.cc services.cc
                               stream_filter.cc)
find_package(OpenSSL REQUIRED)
target_link_libraries(luxpose_server_lib PUBLIC luxpose_storage luxpose_vision luxpose_sample_proto OpenSSL::Crypto
                                                spdlog::spdlog)

find_package(prometheus-cpp CONFIG REQUIRED)
add_library(luxpose_metrics metrics.cc)
target_link_libraries(luxpose_metrics PUBLIC luxpose_server_lib prometheus-cpp::core
                                             prometheus-cpp::pull)

add_executable(luxpose-server main.cc)
target_compile_definitions(luxpose-server PRIVATE LUXPOSE_BUILD="${LUXPOSE_BUILD}")
target_link_libraries(luxpose-server PRIVATE luxpose_metrics gRPC::grpc++_reflection
                                             CLI11::CLI11)
