# SQL only: SQLite and the domain types, nothing of gRPC.
add_library(luxpose_storage database.cc migrations.cc store.cc)
target_link_libraries(luxpose_storage PUBLIC luxpose_model SQLite::SQLite3)
