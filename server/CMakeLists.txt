# The domain behind every RPC (server/domain/): the Engine that wires Cameras,
# Training, Predictor and Monitor, the VersionManager and ModelManager (model versions
# and their aliases), the ExtrinsicsManager, the ReplicaSource (following other servers
# on PostgreSQL) and run uploads. No gRPC.
add_library(luxpose_engine domain/engine.cc domain/cameras.cc domain/training.cc
                           domain/predictor.cc domain/monitor.cc domain/model_choice.cc
                           domain/extrinsics_manager.cc domain/run_upload.cc
                           domain/model_events.cc domain/model_manager.cc
                           domain/version_manager.cc domain/replica_source.cc
                           domain/stream_smoother.cc domain/operator_hints.cc)
target_link_libraries(luxpose_engine PUBLIC luxpose_storage luxpose_vision luxpose_answers
                                            spdlog::spdlog)

# The gRPC edge (server/grpc/): one file per service, each checking the caller and
# translating through wire/; the stream reactors and filters, authentication and
# authorization.
find_package(OpenSSL REQUIRED)
add_library(luxpose_grpc grpc/auth.cc grpc/gate.cc grpc/status_map.cc
                         grpc/calibration_service.cc grpc/model_service.cc
                         grpc/prediction_service.cc grpc/monitoring_service.cc
                         grpc/diagnostics_service.cc grpc/answer_each_reactor.cc
                         grpc/pages.cc)
target_link_libraries(luxpose_grpc PUBLIC luxpose_engine luxpose_wire OpenSSL::Crypto)
find_package(prometheus-cpp CONFIG REQUIRED)
add_library(luxpose_metrics metrics.cc)
target_link_libraries(luxpose_metrics PUBLIC luxpose_grpc prometheus-cpp::core
                                             prometheus-cpp::pull)

add_executable(luxpose-server main.cc)
target_compile_definitions(luxpose-server PRIVATE LUXPOSE_BUILD="${LUXPOSE_BUILD}")
target_link_libraries(luxpose-server PRIVATE luxpose_metrics gRPC::grpc++_reflection
                                             luxpose_health_descriptor luxpose_service_descriptors CLI11::CLI11)
