# libFuzzer harnesses (clang only), added by the root with -DDCSERVO_BUILD_FUZZERS=ON.
# Run: build/fuzz/fuzz_loader CORPUS fuzz/corpus/loader scenarios/paper -max_total_time=60 (see scripts/test.d/fuzz.sh;
# the scenario files themselves seed the loader, fuzz/corpus/ holds only what they do not cover).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DCSERVO_BUILD_FUZZERS needs clang (libFuzzer); CMAKE_CXX_COMPILER is ${CMAKE_CXX_COMPILER_ID}")
endif()
# The library the harnesses call (header-only core aside) carries the coverage instrumentation too, so
# that its own code guides the search; the build's other targets (the tests,
# in scripts/sanitized-build.sh's shared build) link it like any library.
target_compile_options(dcservo PRIVATE -fsanitize=fuzzer-no-link)
foreach(target fuzz_loader fuzz_controller)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE dcservo::dcservo)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
