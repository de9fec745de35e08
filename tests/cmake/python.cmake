# Python tests (pytest, tests/python/): the module built by python/CMakeLists.txt
# against the CLI of the same build. Skipped at configure time when the Python
# module is not built (DCSERVO_BUILD_PYTHON=OFF).
if(TARGET dcservo_python AND TARGET dcservo_cli)
  add_test(NAME python.pytest
    COMMAND ${DCSERVO_PYTHON_EXECUTABLE} -m pytest tests/python -q -p no:cacheprovider -rs
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${DCSERVO_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;DCSERVO_CLI=$<TARGET_FILE:dcservo_cli>;DCSERVO_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg"
    TIMEOUT 900
    LABELS python)
endif()
