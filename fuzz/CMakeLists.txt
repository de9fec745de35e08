# libFuzzer harnesses (clang only), added by the root with -DDCSERVO_BUILD_FUZZERS=ON.
# Run: build/fuzz/fuzz_loader fuzz/corpus/loader -max_total_time=60 (see scripts/test.d/fuzz.sh).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DCSERVO_BUILD_FUZZERS needs clang (libFuzzer); CMAKE_CXX_COMPILER is ${CMAKE_CXX_COMPILER_ID}")
endif()
foreach(target fuzz_loader fuzz_controller)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE dcservo::dcservo)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
