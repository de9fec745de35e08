# Google Benchmark suite (Debian's libbenchmark-dev). Run: scripts/bench.sh
find_package(benchmark REQUIRED)

# The paper cases are scenarios/paper/*.toml, read by the loader: the benchmarks need the library.
if(NOT TARGET dcservo)
  message(STATUS "dcservo benchmarks skipped: they need DCSERVO_BUILD_APPS (the loader)")
  return()
endif()
add_executable(dcservo_bench dcservo_bench.cpp)
target_link_libraries(dcservo_bench PRIVATE benchmark::benchmark dcservo::dcservo)
target_compile_options(dcservo_bench PRIVATE ${DCSERVO_WARNINGS} -Wno-conversion -Wno-float-conversion -Wno-maybe-uninitialized)

# The sixteen paper runs once, with their figures as JSON and the wall time:
# used by bench/reference/compare.py against the NumPy loop.
add_executable(dcservo_paper_runs paper_runs.cpp)
target_link_libraries(dcservo_paper_runs PRIVATE dcservo::dcservo)
target_compile_options(dcservo_paper_runs PRIVATE ${DCSERVO_WARNINGS} -Wno-conversion -Wno-float-conversion -Wno-maybe-uninitialized)

# Coulomb friction on the hybrid exact plant: time ratio against τ_c = 0 (alternating pairs) and
# the figures against a fine RK4 reference of the smooth model (docs/performance.md).
add_executable(dcservo_friction_bench friction_bench.cpp)
target_link_libraries(dcservo_friction_bench PRIVATE dcservo::dcservo)
target_compile_options(dcservo_friction_bench PRIVATE ${DCSERVO_WARNINGS} -Wno-conversion -Wno-float-conversion -Wno-maybe-uninitialized)
