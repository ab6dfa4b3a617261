# The rig simulator: the CNC rail, rendered.
add_library(luxpose_rig render.cc board_views.cc scenes.cc)
target_link_libraries(luxpose_rig PUBLIC luxpose_vision)

# --video writes through OpenCV's videoio, which only the rig needs.
find_package(OpenCV REQUIRED COMPONENTS videoio)
add_executable(luxpose-rig main.cc)
target_link_libraries(luxpose-rig PRIVATE luxpose_rig luxpose_formats CLI11::CLI11
                                          opencv_videoio)
