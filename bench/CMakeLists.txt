# Google Benchmark suite (Debian's libbenchmark-dev). Run: scripts/bench.sh
find_package(benchmark REQUIRED)

add_executable(dcservo_bench dcservo_bench.cpp)
target_link_libraries(dcservo_bench PRIVATE benchmark::benchmark)
# The paper runs from scenarios/paper/*.toml need the loader; without it only the core is benchmarked.
if(TARGET dcservo)
  target_link_libraries(dcservo_bench PRIVATE dcservo::dcservo)
  target_compile_definitions(dcservo_bench PRIVATE DCSERVO_BENCH_HAS_LOADER=1)
else()
  target_link_libraries(dcservo_bench PRIVATE dcservo::riccati)  # paper_cases.hpp designs the LQR gain
endif()
target_compile_options(dcservo_bench PRIVATE ${DCSERVO_WARNINGS} -Wno-conversion -Wno-float-conversion -Wno-maybe-uninitialized)

# The sixteen paper runs once, with their figures as JSON and the wall time:
# used by bench/reference/compare.py against the NumPy loop.
add_executable(dcservo_paper_runs paper_runs.cpp)
target_link_libraries(dcservo_paper_runs PRIVATE dcservo::riccati)
target_compile_options(dcservo_paper_runs PRIVATE ${DCSERVO_WARNINGS} -Wno-conversion -Wno-float-conversion -Wno-maybe-uninitialized)
