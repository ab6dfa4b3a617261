find_package(GTest REQUIRED)
include(GoogleTest)

set(LUXPOSE_DATA_DIR ${PROJECT_SOURCE_DIR}/data)

function(luxpose_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LUXPOSE_DATA_DIR="${LUXPOSE_DATA_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

# Unit tests: in-process, no server, milliseconds each (label "unit", run first by
# scripts/test). Those of the server's parts sit beside the code they test.
function(luxpose_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LUXPOSE_DATA_DIR="${LUXPOSE_DATA_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
endfunction()

set(SERVER_DIR ${PROJECT_SOURCE_DIR}/server)
luxpose_unit_test(model_manager_test ${SERVER_DIR}/domain/model_manager_test.cc)
target_link_libraries(model_manager_test PRIVATE luxpose_engine)
luxpose_unit_test(version_manager_test ${SERVER_DIR}/domain/version_manager_test.cc)
target_link_libraries(version_manager_test PRIVATE luxpose_engine luxpose_formats)
luxpose_unit_test(run_upload_test ${SERVER_DIR}/domain/run_upload_test.cc)
target_link_libraries(run_upload_test PRIVATE luxpose_engine luxpose_formats)
# The domain's parts beside their code, the parts of a real Engine
# (server/domain/test_support.h) on a real SQLite file.
foreach(part cameras training predictor monitor)
  luxpose_unit_test(${part}_test ${SERVER_DIR}/domain/${part}_test.cc)
  target_link_libraries(${part}_test PRIVATE luxpose_engine luxpose_formats)
endforeach()
luxpose_unit_test(stream_smoother_test ${SERVER_DIR}/domain/stream_smoother_test.cc)
target_link_libraries(stream_smoother_test PRIVATE luxpose_engine)
luxpose_unit_test(pages_test ${SERVER_DIR}/grpc/pages_test.cc)
target_link_libraries(pages_test PRIVATE luxpose_grpc)

luxpose_unit_test(regression_test ${PROJECT_SOURCE_DIR}/model/regression_test.cc)
target_link_libraries(regression_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(trainer_test ${PROJECT_SOURCE_DIR}/model/trainer_test.cc)
target_link_libraries(trainer_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(correction_test ${PROJECT_SOURCE_DIR}/model/correction_test.cc)
target_link_libraries(correction_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(light_ranges_test ${PROJECT_SOURCE_DIR}/model/light_ranges_test.cc)
target_link_libraries(light_ranges_test PRIVATE luxpose_model)
luxpose_unit_test(candidates_test ${PROJECT_SOURCE_DIR}/model/candidates_test.cc)
target_link_libraries(candidates_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(interval_test ${PROJECT_SOURCE_DIR}/model/interval_test.cc)
target_link_libraries(interval_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(features_test ${PROJECT_SOURCE_DIR}/model/features_test.cc)
target_link_libraries(features_test PRIVATE luxpose_model)
luxpose_unit_test(retrain_test ${PROJECT_SOURCE_DIR}/model/retrain_test.cc)
target_link_libraries(retrain_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(verification_test ${PROJECT_SOURCE_DIR}/model/verification_test.cc)
target_link_libraries(verification_test PRIVATE luxpose_model)
luxpose_unit_test(paired_comparison_test ${PROJECT_SOURCE_DIR}/model/paired_comparison_test.cc)
target_link_libraries(paired_comparison_test PRIVATE luxpose_model)
# Named for its folder: extrinsics_test is the end-to-end suite below.
luxpose_unit_test(model_extrinsics_test ${PROJECT_SOURCE_DIR}/model/extrinsics_test.cc)
target_link_libraries(model_extrinsics_test PRIVATE luxpose_model)
luxpose_unit_test(run_csv_test ${PROJECT_SOURCE_DIR}/formats/run_csv_test.cc)
target_link_libraries(run_csv_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(plan_json_test ${PROJECT_SOURCE_DIR}/formats/plan_json_test.cc)
target_link_libraries(plan_json_test PRIVATE luxpose_formats)
luxpose_unit_test(version_checks_test ${PROJECT_SOURCE_DIR}/model/version_checks_test.cc)
target_link_libraries(version_checks_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(identifiability_test ${PROJECT_SOURCE_DIR}/model/identifiability_test.cc)
target_link_libraries(identifiability_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(edge_checks_test ${PROJECT_SOURCE_DIR}/model/edge_checks_test.cc)
target_link_libraries(edge_checks_test PRIVATE luxpose_model)
luxpose_unit_test(folds_test ${PROJECT_SOURCE_DIR}/model/folds_test.cc)
target_link_libraries(folds_test PRIVATE luxpose_model)
luxpose_unit_test(activation_rule_test ${PROJECT_SOURCE_DIR}/model/activation_rule_test.cc)
target_link_libraries(activation_rule_test PRIVATE luxpose_model luxpose_formats)
luxpose_unit_test(scale_check_test ${PROJECT_SOURCE_DIR}/model/scale_check_test.cc)
target_link_libraries(scale_check_test PRIVATE luxpose_model)
luxpose_unit_test(calibration_plan_test ${PROJECT_SOURCE_DIR}/model/calibration_plan_test.cc)
target_link_libraries(calibration_plan_test PRIVATE luxpose_model)
luxpose_unit_test(wire_test ${PROJECT_SOURCE_DIR}/wire/wire_test.cc
                  ${PROJECT_SOURCE_DIR}/wire/interval_wire_test.cc
                  ${PROJECT_SOURCE_DIR}/wire/model_version_wire_test.cc
                  ${PROJECT_SOURCE_DIR}/wire/verification_wire_test.cc
                  ${PROJECT_SOURCE_DIR}/wire/enums_wire_test.cc)
target_link_libraries(wire_test PRIVATE luxpose_wire)

# Beside their code too, but against real parts that take seconds: the storage suite on
# SQLite and PostgreSQL, detection on rendered and real images.
luxpose_test(storage_test ${PROJECT_SOURCE_DIR}/storage/storage_test.cc)
target_link_libraries(storage_test PRIVATE luxpose_storage luxpose_formats)
luxpose_test(store_versions_test ${PROJECT_SOURCE_DIR}/storage/store_versions_test.cc)
target_link_libraries(store_versions_test PRIVATE luxpose_storage luxpose_formats)
luxpose_test(store_migrations_test ${PROJECT_SOURCE_DIR}/storage/store_migrations_test.cc)
target_link_libraries(store_migrations_test PRIVATE luxpose_storage luxpose_formats)

# Tests against real processes: the built server and CLI.
add_library(luxpose_test_support test_support.cc)
target_link_libraries(luxpose_test_support PUBLIC luxpose_formats luxpose_proto GTest::gtest
                                           PRIVATE gRPC::grpc)
target_compile_definitions(luxpose_test_support PRIVATE
  LUXPOSE_DATA_DIR="${LUXPOSE_DATA_DIR}"
  LUXPOSE_SERVER_BIN="$<TARGET_FILE:luxpose-server>"
  LUXPOSECTL_BIN="$<TARGET_FILE:luxposectl>")
add_dependencies(luxpose_test_support luxpose-server luxposectl)

luxpose_test(integration_test integration_test.cc)
target_link_libraries(integration_test PRIVATE luxpose_test_support luxpose_client luxpose_model)

luxpose_test(printables_test printables_test.cc)
target_link_libraries(printables_test PRIVATE luxpose_test_support luxpose_vision)
target_compile_definitions(printables_test
                           PRIVATE LUXPOSE_RIG_BIN="$<TARGET_FILE:luxpose-rig>")
add_dependencies(printables_test luxpose-rig)

luxpose_test(cli_test cli_test.cc)
target_link_libraries(cli_test PRIVATE luxpose_test_support luxpose_report_check
                               nlohmann_json::nlohmann_json)

luxpose_test(vision_test ${PROJECT_SOURCE_DIR}/vision/vision_test.cc)
target_link_libraries(vision_test PRIVATE luxpose_vision luxpose_rig)

luxpose_test(apriltag_test ${PROJECT_SOURCE_DIR}/vision/apriltag_test.cc)
target_link_libraries(apriltag_test PRIVATE luxpose_vision luxpose_rig)

luxpose_test(tilt_test ${PROJECT_SOURCE_DIR}/vision/tilt_test.cc)
target_link_libraries(tilt_test PRIVATE luxpose_vision luxpose_rig)

luxpose_test(tracker_test ${PROJECT_SOURCE_DIR}/vision/tracker_test.cc)
target_link_libraries(tracker_test PRIVATE luxpose_vision luxpose_rig)

# Natural photos unpacked by scripts/setup (Debian's python3-skimage sample images).
luxpose_test(false_positive_test ${PROJECT_SOURCE_DIR}/vision/false_positive_test.cc)
target_link_libraries(false_positive_test PRIVATE luxpose_vision)
target_compile_definitions(false_positive_test
                           PRIVATE LUXPOSE_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/build-tools/photos")

# Real photos of printed markers unpacked by scripts/setup (OpenCV's tutorial images).
luxpose_test(border_trace_test ${PROJECT_SOURCE_DIR}/vision/border_trace_test.cc)
target_link_libraries(border_trace_test PRIVATE luxpose_vision luxpose_rig)
target_compile_definitions(border_trace_test PRIVATE
  LUXPOSE_DOC_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/build-tools/opencv-photos")
luxpose_test(aruco_search_test ${PROJECT_SOURCE_DIR}/vision/aruco_search_test.cc)
target_link_libraries(aruco_search_test PRIVATE luxpose_vision luxpose_rig)
target_compile_definitions(aruco_search_test PRIVATE
  LUXPOSE_DOC_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/build-tools/opencv-photos"
  LUXPOSE_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/build-tools/photos")

luxpose_test(doc_photos_test ${PROJECT_SOURCE_DIR}/vision/doc_photos_test.cc)
target_link_libraries(doc_photos_test PRIVATE luxpose_vision)
target_compile_definitions(doc_photos_test PRIVATE
  LUXPOSE_DOC_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/build-tools/opencv-photos")

foreach(name frames_test frame_predict_test)
  luxpose_test(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE luxpose_test_support luxpose_client luxpose_rig
                                        nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE LUXPOSE_RIG_BIN="$<TARGET_FILE:luxpose-rig>")
  add_dependencies(${name} luxpose-rig)
endforeach()

# A calibration day through luxposectl: what the CLI says at each step.
luxpose_test(calibration_day_test calibration_day_test.cc)
target_link_libraries(calibration_day_test PRIVATE luxpose_test_support
                                                   nlohmann_json::nlohmann_json ${OpenCV_LIBS}
                                                   opencv_videoio)
target_compile_definitions(calibration_day_test PRIVATE
  LUXPOSE_RIG_BIN="$<TARGET_FILE:luxpose-rig>")
add_dependencies(calibration_day_test luxpose-rig)

# luxposectl capture through a real VideoCapture backend (a rig run recorded as AVI),
# with a light command and at a pseudo-terminal's prompt.
luxpose_test(capture_test capture_test.cc)
target_link_libraries(capture_test PRIVATE luxpose_test_support luxpose_formats
                                           nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_compile_definitions(capture_test PRIVATE
  LUXPOSE_RIG_BIN="$<TARGET_FILE:luxpose-rig>" LUXPOSECTL_BIN="$<TARGET_FILE:luxposectl>")
add_dependencies(capture_test luxpose-rig)

# The guards of calibration day: a misconfigured camera named, activate-if-better.
luxpose_test(calibration_guards_test calibration_guards_test.cc)
target_link_libraries(calibration_guards_test PRIVATE luxpose_test_support luxpose_vision
                                                      nlohmann_json::nlohmann_json)
target_compile_definitions(calibration_guards_test PRIVATE
  LUXPOSE_RIG_BIN="$<TARGET_FILE:luxpose-rig>")
add_dependencies(calibration_guards_test luxpose-rig)

# Model versions and aliases end to end: training, activation, rollback, hot swap.
luxpose_test(versions_test versions_test.cc)
target_link_libraries(versions_test PRIVATE luxpose_test_support luxpose_client
                                          nlohmann_json::nlohmann_json)

luxpose_test(monitoring_test monitoring_test.cc)
target_link_libraries(monitoring_test PRIVATE luxpose_test_support luxpose_client
                                             nlohmann_json::nlohmann_json)

luxpose_test(extrinsics_test extrinsics_test.cc)
target_link_libraries(extrinsics_test PRIVATE luxpose_test_support luxpose_client luxpose_rig
                                             nlohmann_json::nlohmann_json)

luxpose_test(metrics_test metrics_test.cc)
target_link_libraries(metrics_test PRIVATE luxpose_test_support luxpose_client luxpose_rig)
target_compile_definitions(metrics_test PRIVATE LUXPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

luxpose_test(shutdown_test shutdown_test.cc)
target_link_libraries(shutdown_test PRIVATE luxpose_test_support luxpose_client)

luxpose_test(crash_test crash_test.cc)
target_link_libraries(crash_test PRIVATE luxpose_test_support luxpose_client SQLite::SQLite3)

luxpose_test(auth_test auth_test.cc)
target_link_libraries(auth_test PRIVATE luxpose_test_support luxpose_client luxpose_grpc
                                        nlohmann_json::nlohmann_json)
target_compile_definitions(auth_test PRIVATE LUXPOSE_SERVER_BIN="$<TARGET_FILE:luxpose-server>")

luxpose_test(tls_test tls_test.cc)
target_link_libraries(tls_test PRIVATE luxpose_test_support luxpose_client)
target_compile_definitions(tls_test PRIVATE LUXPOSE_SERVER_BIN="$<TARGET_FILE:luxpose-server>")

luxpose_test(validation_test validation_test.cc)
target_link_libraries(validation_test PRIVATE luxpose_test_support luxpose_client)

# Imports and stored versions that cannot take the server down.
luxpose_test(stored_versions_test stored_versions_test.cc)
target_link_libraries(stored_versions_test PRIVATE luxpose_test_support luxpose_client
                                                   SQLite::SQLite3)

luxpose_test(load_test load_test.cc)
target_link_libraries(load_test PRIVATE luxpose_test_support luxpose_client)

if(LUXPOSE_BENCH)
  # The whole benchmark script at tiny sizes: everything runs and every result is written.
  # Figures are not checked (these machines are noisy); see scripts/bench.
  add_test(NAME bench_smoke
           COMMAND env BENCH_SMOKE=1 BENCH_BUILD=0 BUILD_DIR=${CMAKE_BINARY_DIR}
                   BENCH_OUT=${CMAKE_BINARY_DIR}/bench-smoke.json
                   ${PROJECT_SOURCE_DIR}/scripts/bench)
  set_tests_properties(bench_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

luxpose_test(replicas_test replicas_test.cc)
target_link_libraries(replicas_test PRIVATE luxpose_test_support luxpose_client luxpose_storage)

# The deployment files against each other and against the server's flags; yamllint.
add_test(NAME deploy_manifests
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.py
                 --server $<TARGET_FILE:luxpose-server> --root ${PROJECT_SOURCE_DIR})

# The calibration report in headless Chromium (client/report.h): report_check renders a
# page and reads back what the browser drew; report_render_test uses it on real data.
add_library(luxpose_report_check report_check.cc)
target_link_libraries(luxpose_report_check PUBLIC nlohmann_json::nlohmann_json
                                           PRIVATE opencv_core opencv_imgcodecs)

luxpose_test(report_render_test report_render_test.cc)
target_link_libraries(report_render_test PRIVATE luxpose_report luxpose_report_check
                                                 luxpose_formats Eigen3::Eigen)

# Light ranges on simulated calibration data: several runs of one camera make per-range
# models win where one run is too small for them.
luxpose_test(ranges_test ranges_test.cc)
target_link_libraries(ranges_test PRIVATE luxpose_rig luxpose_model)

# The One Euro filter of PredictStream on rig-simulated video, through a real server.
luxpose_test(filter_test filter_test.cc)
target_link_libraries(filter_test PRIVATE luxpose_test_support luxpose_client luxpose_rig)

# ---------------------------------------------------------------------------------------
# The independent-client suite (tests/python/): Python 3 with Debian's python3-grpcio and
# python3-protobuf, stubs generated from proto/ at build time, against a real
# luxpose-server and luxposectl. Its generated stubs live in the build folder only.
# contract_edges_test.py holds the edges of the contract; a class still marked @defect
# (a known defect) is skipped unless
# LUXPOSE_DEFECT_TESTS=1.
# Every tests/python/*_test.py is one of its suites, found by the pattern below: so is
# front_proxy_test.py, which runs deploy/haproxy.cfg's HAProxy (installed by
# scripts/setup; the suite skips it where haproxy is missing) in front of a server.
# The system interpreter, whose dist-packages hold python3-grpcio and python3-protobuf,
# ahead of any other python3 on PATH (HINTS are searched before PATH).
find_program(LUXPOSE_PYTHON3 python3 HINTS /usr/bin REQUIRED)

# The suite uses the luxpose package's stubs (client/python: build/python), and reads
# every failed call's google.rpc.Status with stubs of its own, generated here as a client
# author would (python_stubs/google/rpc), independent of the package's own reading.
set(LUXPOSE_PY_STUBS ${CMAKE_CURRENT_BINARY_DIR}/python_stubs)
set(LUXPOSE_PY_RPC_PROTOS ${PROJECT_SOURCE_DIR}/proto/google/rpc/status.proto
                          ${PROJECT_SOURCE_DIR}/proto/google/rpc/error_info.proto)
set(LUXPOSE_PY_STUB_FILES ${LUXPOSE_PY_STUBS}/google/rpc/status_pb2.py
                          ${LUXPOSE_PY_STUBS}/google/rpc/error_info_pb2.py)
add_custom_command(
  OUTPUT ${LUXPOSE_PY_STUB_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LUXPOSE_PY_STUBS}
  COMMAND protobuf::protoc ARGS --proto_path=${PROJECT_SOURCE_DIR}/proto
          --python_out=${LUXPOSE_PY_STUBS} ${LUXPOSE_PY_RPC_PROTOS}
  DEPENDS ${LUXPOSE_PY_RPC_PROTOS}
  COMMENT "protoc google/rpc (Python stubs of the test suite)")
# A v1 client as built before the contract was split (released_client_test.py): stubs of
# the released single file, in a folder of their own.
set(LUXPOSE_PY_RELEASED_STUBS ${CMAKE_CURRENT_BINARY_DIR}/python_released_stubs)
set(LUXPOSE_RELEASED_PROTO ${CMAKE_CURRENT_SOURCE_DIR}/released_proto/luxpose/v1/luxpose.proto)
set(LUXPOSE_PY_RELEASED_FILES ${LUXPOSE_PY_RELEASED_STUBS}/luxpose/v1/luxpose_pb2.py
                              ${LUXPOSE_PY_RELEASED_STUBS}/luxpose/v1/luxpose_pb2_grpc.py)
add_custom_command(
  OUTPUT ${LUXPOSE_PY_RELEASED_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LUXPOSE_PY_RELEASED_STUBS}
  COMMAND protobuf::protoc ARGS --proto_path=${CMAKE_CURRENT_SOURCE_DIR}/released_proto
          --python_out=${LUXPOSE_PY_RELEASED_STUBS} --grpc_python_out=${LUXPOSE_PY_RELEASED_STUBS}
          --plugin=protoc-gen-grpc_python=${GRPC_PYTHON_PLUGIN} ${LUXPOSE_RELEASED_PROTO}
  DEPENDS ${LUXPOSE_RELEASED_PROTO}
  COMMENT "protoc the released v1 contract (Python stubs of the test suite)")
add_custom_target(luxpose_python_stubs ALL DEPENDS ${LUXPOSE_PY_STUB_FILES}
                                                   ${LUXPOSE_PY_RELEASED_FILES} luxpose_python)

# The contract's lint and its compatibility with the released v1 (buf.yaml), with the buf
# scripts/setup installs.
set(LUXPOSE_BUF ${PROJECT_SOURCE_DIR}/build-tools/node_modules/.bin/buf)
add_test(NAME proto_lint COMMAND ${LUXPOSE_BUF} lint WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME proto_breaking
         COMMAND ${LUXPOSE_BUF} breaking --against tests/released_proto
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The deployment's alert rules, checked and run against their test series.
add_test(NAME prometheus_rules
         COMMAND promtool test rules ${PROJECT_SOURCE_DIR}/deploy/alerts_test.yml)

add_test(NAME python_client
         COMMAND ${LUXPOSE_PYTHON3} -X faulthandler -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python
                 -p "*_test.py" -v)
# GRPC_ENABLE_FORK_SUPPORT=0: the suite starts servers, proxies and the CLI with
# subprocess while its channels are live; gRPC's fork handlers (useless to a fork that
# only execs) can crash the interpreter inside that fork on a busy machine.
set_tests_properties(python_client PROPERTIES
  TIMEOUT 480
  ENVIRONMENT
  "GRPC_ENABLE_FORK_SUPPORT=0;LUXPOSE_PY_PACKAGE=${LUXPOSE_PY_DIR};LUXPOSE_PY_STUBS=${LUXPOSE_PY_STUBS};LUXPOSE_PY_RELEASED_STUBS=${LUXPOSE_PY_RELEASED_STUBS};LUXPOSE_EXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples;LUXPOSE_SERVER_BIN=$<TARGET_FILE:luxpose-server>;LUXPOSECTL_BIN=$<TARGET_FILE:luxposectl>;LUXPOSE_DATA_DIR=${LUXPOSE_DATA_DIR};LUXPOSE_SANITIZED=$<BOOL:${LUXPOSE_SANITIZE}>;PYTHONPYCACHEPREFIX=${CMAKE_CURRENT_BINARY_DIR}/python_cache")

luxpose_test(intrinsics_calibration_test
             ${PROJECT_SOURCE_DIR}/vision/intrinsics_calibration_test.cc)
target_link_libraries(intrinsics_calibration_test PRIVATE luxpose_vision luxpose_rig)

# Where a version answers: the image span, the edge checks, the plan and multi-run training.
luxpose_test(answer_domain_test answer_domain_test.cc)
target_link_libraries(answer_domain_test PRIVATE luxpose_test_support luxpose_client
                                          nlohmann_json::nlohmann_json)
