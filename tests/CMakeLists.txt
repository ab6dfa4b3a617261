find_package(GTest REQUIRED)
include(GoogleTest)

set(LUXPOSE_DATA_DIR ${PROJECT_SOURCE_DIR}/data)

function(luxpose_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LUXPOSE_DATA_DIR="${LUXPOSE_DATA_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

luxpose_test(model_test model_test.cc)
target_link_libraries(model_test PRIVATE luxpose_model luxpose_run_csv)

luxpose_test(storage_test storage_test.cc)
target_link_libraries(storage_test PRIVATE luxpose_storage luxpose_run_csv)
