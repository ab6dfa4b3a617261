# Vision: marker detection and pose from frames (OpenCV 4.6 contrib aruco, libapriltag
# 3.3). No gRPC.
add_library(luxpose_vision dictionary.cc apriltag_family.cc apriltag_finder.cc
            marker_image.cc edge_refine.cc intrinsics_yaml.cc frame.cc lens.cc detector.cc
            border_check.cc board_image.cc png_dpi.cc print_pdf.cc intrinsics_calibration.cc settle.cc stop.cc flip_gate.cc tracker.cc border_trace.cc aruco_search.cc)
target_link_libraries(luxpose_vision PUBLIC luxpose_model ${OpenCV_LIBS}
                      PRIVATE apriltag::apriltag apriltag::apriltag-utils)
target_include_directories(luxpose_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Frames from cameras, streams and recordings (OpenCV's videoio): for the CLI's capture,
# kept out of luxpose_vision so that the server does not load videoio and its backends.
find_package(OpenCV REQUIRED COMPONENTS videoio)
add_library(luxpose_frame_source frame_source.cc)
target_link_libraries(luxpose_frame_source PUBLIC luxpose_vision opencv_videoio)
