# libFuzzer harnesses (clang only; scripts/fuzz builds them in build-fuzz with
# AddressSanitizer and UndefinedBehaviorSanitizer, and runs each for a bounded time).
foreach(name csv frame requests)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_csv PRIVATE luxpose_formats)
target_link_libraries(fuzz_frame PRIVATE luxpose_vision)
target_link_libraries(fuzz_requests PRIVATE luxpose_storage luxpose_wire)
