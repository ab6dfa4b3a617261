# The rig simulator: the CNC rail, rendered.
add_library(luxpose_rig render.cc board_views.cc scenes.cc)
target_link_libraries(luxpose_rig PUBLIC luxpose_vision)

add_executable(luxpose-rig main.cc)
target_link_libraries(luxpose-rig PRIVATE luxpose_rig CLI11::CLI11)
