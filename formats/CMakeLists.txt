# The files an operator brings: CSV of calibration runs and verifications, and the
# manifest of a folder of frames. Read into model/ types; no gRPC, no storage. Shared by
# the CLI, the tools and the tests.
add_library(luxpose_formats csv.cc run_csv.cc verification_csv.cc frame_manifest.cc
            plan_json.cc)
target_link_libraries(luxpose_formats PUBLIC luxpose_model nlohmann_json::nlohmann_json)
