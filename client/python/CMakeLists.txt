# The Python client package `luxpose` for robot controllers: the hand-written wrapper
# (client/python/luxpose/), the stubs generated from proto/ (luxpose/v1/), and the
# descriptors of google.rpc.Status and ErrorInfo it reads refusals with, all in
# ${PROJECT_BINARY_DIR}/python: importable with PYTHONPATH=build/python, installable
# offline with pip install --no-build-isolation build/python. Generated files live in
# the build folder only.
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
set(LUXPOSE_PY_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set(PKG ${LUXPOSE_PY_DIR}/luxpose)
set(PROTO_DIR ${PROJECT_SOURCE_DIR}/proto)
set(V1_PROTOS)
set(STUBS)
foreach(name ${LUXPOSE_PROTO_NAMES})
  list(APPEND V1_PROTOS ${PROTO_DIR}/luxpose/v1/${name}.proto)
  list(APPEND STUBS ${PKG}/v1/${name}_pb2.py ${PKG}/v1/${name}_pb2_grpc.py)
endforeach()
set(RPC_PROTOS ${PROTO_DIR}/google/rpc/status.proto ${PROTO_DIR}/google/rpc/error_info.proto)

add_custom_command(
  OUTPUT ${STUBS} ${PKG}/v1/__init__.py
  # The folder holds only what this generates (luxpose.wire gathers every module in it):
  # stubs of files since removed from proto/ must not linger.
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${PKG}/v1
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PKG}/v1
  COMMAND protobuf::protoc ARGS --proto_path=${PROTO_DIR} --python_out=${LUXPOSE_PY_DIR}
          --grpc_python_out=${LUXPOSE_PY_DIR}
          --plugin=protoc-gen-grpc_python=${GRPC_PYTHON_PLUGIN} ${V1_PROTOS}
  COMMAND ${CMAKE_COMMAND} -E touch ${PKG}/v1/__init__.py
  DEPENDS ${V1_PROTOS}
  COMMENT "protoc luxpose/v1 (Python package)")

# google.rpc's two messages as a descriptor set the package loads into a pool of its
# own: nothing is registered under google.rpc in the process (a controller may also use
# googleapis-common-protos) and nothing is installed under google/.
set(RPC_SET ${PKG}/error_details.binpb)
add_custom_command(
  OUTPUT ${RPC_SET}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PKG}
  COMMAND protobuf::protoc ARGS --proto_path=${PROTO_DIR} --include_imports
          --descriptor_set_out=${RPC_SET} ${RPC_PROTOS}
  DEPENDS ${RPC_PROTOS}
  COMMENT "protoc google/rpc (descriptor set for the Python package)")

file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/luxpose/*.py)
set(COPIED)
foreach(src ${SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml)
  get_filename_component(name ${src} NAME)
  if(name STREQUAL "pyproject.toml")
    set(dst ${LUXPOSE_PY_DIR}/${name})
  else()
    set(dst ${PKG}/${name})
  endif()
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${dst}
                     DEPENDS ${src})
  list(APPEND COPIED ${dst})
endforeach()

add_custom_target(luxpose_python ALL DEPENDS ${STUBS} ${PKG}/v1/__init__.py ${RPC_SET}
                                             ${COPIED})
