# The one place where the wire contract (luxpose.v1) meets the domain: every conversion
# between generated messages and the types of model/, vision/ and storage/, both ways.
# Shared by the server and the client; no gRPC calls, no logic of the method.
add_library(luxpose_wire sample.cc camera.cc model_version.cc interval.cc vision.cc prediction.cc answers.cc enums.cc
                         events.cc verification.cc extrinsics.cc)
target_link_libraries(luxpose_wire PUBLIC luxpose_proto luxpose_answers)
