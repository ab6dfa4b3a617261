# The client library: typed calls over one channel, and JSON forms for the CLI.
add_library(luxpose_client client.cc proto_json.cc answer_json.cc model_json.cc report_document.cc extrinsics_files.cc)
target_link_libraries(luxpose_client PUBLIC luxpose_proto luxpose_wire luxpose_formats nlohmann_json::nlohmann_json)

# Capturing calibration runs from a camera (capture.h): frames through OpenCV's videoio
# into folders that `upload --frames` reads. No gRPC.
add_library(luxpose_capture capture.cc)
target_link_libraries(luxpose_capture PUBLIC luxpose_formats luxpose_frame_source)

# The CLI: a small main, one file per command group in cli/, text forms of the messages
# beside their JSON forms. fmt comes with spdlog (Debian's libspdlog-dev needs libfmt-dev).
find_package(fmt CONFIG REQUIRED)
add_executable(luxposectl luxposectl.cc text_output.cc cli/common.cc cli/camera.cc
                          cli/runs.cc cli/train.cc cli/models.cc cli/predict.cc cli/evaluate.cc cli/health.cc
                          cli/printables.cc cli/calibrate.cc cli/verify.cc cli/extrinsics.cc
                          cli/plan.cc cli/capture.cc)
target_link_libraries(luxposectl PRIVATE luxpose_client luxpose_report luxpose_vision
                                         luxpose_capture
                                         CLI11::CLI11 fmt::fmt)

# The calibration report: one offline HTML page with Chart.js and the data inlined. The
# template and Chart.js (client/report/) are embedded into a generated source file.
set(LUXPOSE_REPORT_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cc)
add_custom_command(
  OUTPUT ${LUXPOSE_REPORT_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/report/report_template.html
          -DCHART_JS=${CMAKE_CURRENT_SOURCE_DIR}/report/chart.umd.js
          -DOUTPUT=${LUXPOSE_REPORT_ASSETS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/report/embed_assets.cmake
  DEPENDS report/embed_assets.cmake report/report_template.html report/chart.umd.js
  COMMENT "Embedding the report template and Chart.js"
  VERBATIM)
add_library(luxpose_report report.cc ${LUXPOSE_REPORT_ASSETS})
target_link_libraries(luxpose_report PUBLIC nlohmann_json::nlohmann_json)
add_subdirectory(python)
