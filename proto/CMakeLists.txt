# The v1 contract, one file per concept and one per service (proto/README.md). Generated
# code lives in the build folder only.
set(LUXPOSE_PROTO_NAMES
    camera run detection extrinsics model_version model_management model_report
    prediction monitoring calibration_service model_service prediction_service
    diagnostics_service monitoring_service)
set(LUXPOSE_PROTO_NAMES ${LUXPOSE_PROTO_NAMES} CACHE INTERNAL "")
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR})
get_target_property(GRPC_CPP_PLUGIN gRPC::grpc_cpp_plugin LOCATION)
set(PROTO_SRC)
foreach(name ${LUXPOSE_PROTO_NAMES})
  list(APPEND PROTO_SRC ${CMAKE_CURRENT_SOURCE_DIR}/luxpose/v1/${name}.proto)
endforeach()
set(GEN_FILES)
set(SERVICE_DESCRIPTORS)
foreach(name ${LUXPOSE_PROTO_NAMES})
  set(out ${GEN_DIR}/luxpose/v1/${name}.pb.cc ${GEN_DIR}/luxpose/v1/${name}.pb.h)
  set(grpc_args)
  if(name MATCHES "_service$")
    list(APPEND out ${GEN_DIR}/luxpose/v1/${name}.grpc.pb.cc
         ${GEN_DIR}/luxpose/v1/${name}.grpc.pb.h)
    list(APPEND SERVICE_DESCRIPTORS ${GEN_DIR}/luxpose/v1/${name}.pb.cc)
    set(grpc_args --grpc_out=${GEN_DIR} --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN})
  endif()
  # Each file's imports are among PROTO_SRC: a change to any regenerates it.
  add_custom_command(
    OUTPUT ${out}
    COMMAND protobuf::protoc ARGS --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
            --cpp_out=${GEN_DIR} ${grpc_args}
            ${CMAKE_CURRENT_SOURCE_DIR}/luxpose/v1/${name}.proto
    DEPENDS ${PROTO_SRC}
    COMMENT "protoc luxpose/v1/${name}.proto")
  list(APPEND GEN_FILES ${out})
endforeach()

# google.rpc.Status and ErrorInfo (AIP-193): the details of every failed call.
set(RPC_PROTOS status error_info)
set(RPC_FILES)
foreach(name ${RPC_PROTOS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/google/rpc/${name}.proto)
  set(out ${GEN_DIR}/google/rpc/${name}.pb.cc ${GEN_DIR}/google/rpc/${name}.pb.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND protobuf::protoc ARGS --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
            --cpp_out=${GEN_DIR} ${src}
    DEPENDS ${src}
    COMMENT "protoc google/rpc/${name}.proto")
  list(APPEND RPC_FILES ${out})
endforeach()

# A *_service.pb.cc holds only its service's descriptor, which no code references: in a
# static library the linker would drop it, and the server's reflection and its metrics'
# method names (server/metrics.cc) would not know the service. The server links them as
# objects (luxpose_service_descriptors), so they are always there.
list(REMOVE_ITEM GEN_FILES ${SERVICE_DESCRIPTORS})
add_library(luxpose_proto ${GEN_FILES} ${RPC_FILES})
target_include_directories(luxpose_proto PUBLIC ${GEN_DIR})
target_link_libraries(luxpose_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_compile_options(luxpose_proto PRIVATE -Wno-unused-parameter)

add_library(luxpose_service_descriptors OBJECT ${SERVICE_DESCRIPTORS})
target_link_libraries(luxpose_service_descriptors PUBLIC luxpose_proto)
target_compile_options(luxpose_service_descriptors PRIVATE -Wno-unused-parameter)

# The health protocol's descriptor, linked into the server so that reflection describes
# grpc.health.v1.Health (gRPC's default health service answers it). Messages only.
set(HEALTH_PROTO ${CMAKE_CURRENT_SOURCE_DIR}/grpc/health/v1/health.proto)
set(HEALTH_SRC ${GEN_DIR}/grpc/health/v1/health.pb.cc)
add_custom_command(
  OUTPUT ${HEALTH_SRC} ${GEN_DIR}/grpc/health/v1/health.pb.h
  COMMAND protobuf::protoc ARGS --proto_path=${CMAKE_CURRENT_SOURCE_DIR} --cpp_out=${GEN_DIR}
          ${HEALTH_PROTO}
  DEPENDS ${HEALTH_PROTO}
  COMMENT "protoc grpc/health/v1/health.proto")
# An object library: its objects are always linked, so the descriptor's registration is
# never dropped although nothing references it.
add_library(luxpose_health_descriptor OBJECT ${HEALTH_SRC})
target_include_directories(luxpose_health_descriptor PUBLIC ${GEN_DIR})
target_link_libraries(luxpose_health_descriptor PUBLIC protobuf::libprotobuf)
target_compile_options(luxpose_health_descriptor PRIVATE -Wno-unused-parameter)
