# Vision: marker detection and pose from frames (OpenCV 4.6 contrib aruco). No gRPC.
add_library(luxpose_vision dictionary.cc intrinsics_yaml.cc frame.cc detector.cc stop.cc)
target_link_libraries(luxpose_vision PUBLIC luxpose_model ${OpenCV_LIBS})
target_include_directories(luxpose_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
