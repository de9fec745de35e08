# libFuzzer harnesses (clang only), added by the root with -DDCSERVO_BUILD_FUZZERS=ON.
# Run: build/fuzz/fuzz_loader CORPUS fuzz/corpus/loader scenarios/paper -max_total_time=60 (see scripts/test.d/fuzz.sh;
# the scenario files themselves seed the loader, fuzz/corpus/ holds only what they do not cover).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DCSERVO_BUILD_FUZZERS needs clang (libFuzzer); CMAKE_CXX_COMPILER is ${CMAKE_CXX_COMPILER_ID}")
endif()
if(NOT TARGET dcservo)
  message(FATAL_ERROR "DCSERVO_BUILD_FUZZERS needs libdcservo (DCSERVO_BUILD_APPS=ON)")
endif()
# A static libdcservo (-DDCSERVO_SHARED_LIBS=OFF, as scripts/sanitized-build.sh
# configures it) carries libFuzzer's coverage instrumentation too, so that the
# library's own code guides the search; the build's other executables (the
# tests) link it like any library, the sanitizer runtime supplying the
# coverage callbacks. A shared libdcservo links with --no-undefined, where
# nothing would supply them, so it is left uninstrumented.
if(NOT DCSERVO_SHARED_LIBS)
  target_compile_options(dcservo PRIVATE -fsanitize=fuzzer-no-link)
endif()
foreach(target fuzz_loader fuzz_controller)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE dcservo::dcservo)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
