# SQL only: the domain types on SQLite (embedded, the default) or PostgreSQL (libpq);
# nothing of gRPC.
find_path(LIBPQ_INCLUDE_DIR libpq-fe.h PATH_SUFFIXES postgresql REQUIRED)
find_library(LIBPQ_LIBRARY pq REQUIRED)
add_library(luxpose_storage database.cc copy_rows.cc sqlite_backend.cc postgres_backend.cc change_feed.cc migrations.cc
                            shared_database.cc store.cc camera_table.cc run_table.cc version_table.cc extrinsics_table.cc
                            verification_table.cc version_details.cc)
target_include_directories(luxpose_storage PRIVATE ${LIBPQ_INCLUDE_DIR})
target_link_libraries(luxpose_storage PUBLIC luxpose_model SQLite::SQLite3
                                      PRIVATE nlohmann_json::nlohmann_json
                                      PRIVATE ${LIBPQ_LIBRARY})
