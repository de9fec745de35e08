# The compiled-Python peer of the benchmarks (bench/reference/numba_loop.py, an
# independent implementation of the model: exact ZOH from scipy.linalg.expm,
# the four controllers, the paper RLS) computes the sixteen paper runs' figures
# as dcservo does: 1 s per run, tolerances of bench/reference/compare.py.
if(TARGET dcservo_paper_runs)
  add_test(NAME bench.numba_peer_agrees
    COMMAND ${DCSERVO_PYTHON_INTERPRETER} ${PROJECT_SOURCE_DIR}/bench/reference/compare.py
            --runner $<TARGET_FILE:dcservo_paper_runs> --duration 1 --repeat 1 --peers numba)
  set_tests_properties(bench.numba_peer_agrees PROPERTIES LABELS bench TIMEOUT 300)
endif()
