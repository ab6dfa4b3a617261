# The domain behind every RPC: the Engine (cameras, runs, training, prediction, frames),
# the VersionManager and ModelManager (model versions and their aliases), the
# ReplicaSource (following other servers on PostgreSQL) and run uploads. No gRPC.
add_library(luxpose_engine engine.cc engine_frames.cc engine_verify.cc engine_extrinsics.cc extrinsics_manager.cc run_upload.cc model_events.cc
                           model_manager.cc version_manager.cc replica_source.cc)
target_link_libraries(luxpose_engine PUBLIC luxpose_storage luxpose_vision spdlog::spdlog)

# The gRPC edge: services that translate (through wire/) and check, the stream
# reactors and filters, authentication and authorization.
find_package(OpenSSL REQUIRED)
add_library(luxpose_grpc auth.cc gate.cc services.cc answer_each_reactor.cc
                         stream_filter.cc frame_stream_filter.cc pages.cc)
target_link_libraries(luxpose_grpc PUBLIC luxpose_engine luxpose_wire OpenSSL::Crypto)

find_package(prometheus-cpp CONFIG REQUIRED)
add_library(luxpose_metrics metrics.cc)
target_link_libraries(luxpose_metrics PUBLIC luxpose_grpc prometheus-cpp::core
                                             prometheus-cpp::pull)

add_executable(luxpose-server main.cc)
target_compile_definitions(luxpose-server PRIVATE LUXPOSE_BUILD="${LUXPOSE_BUILD}")
target_link_libraries(luxpose-server PRIVATE luxpose_metrics gRPC::grpc++_reflection
                                             luxpose_health_descriptor CLI11::CLI11)
