# What the server's domain answers, as plain values of model/ and vision/ types: below
# both the domain (server/domain/) and the wire (wire/), so that every conversion of an
# answer lives in wire/. Headers only.
add_library(luxpose_answers INTERFACE)
target_link_libraries(luxpose_answers INTERFACE luxpose_model luxpose_vision)
