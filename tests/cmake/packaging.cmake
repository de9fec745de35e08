# Packaging tests (label "package"): the Python install folder is on the
# interpreter's sys.path, pip installs the module from a copy of the tree. The
# Debian packages are checked by the CI stage scripts/test.d/packages.sh (they
# need the build configured for /usr).
add_test(NAME package.python_dir
  COMMAND ${CMAKE_COMMAND} -DPYTHON=${DCSERVO_PYTHON_INTERPRETER} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/python_dir_check.cmake)
set_tests_properties(package.python_dir PROPERTIES LABELS package TIMEOUT 60)
if(TARGET dcservo_python)
  add_test(NAME package.pip
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/pip_check.sh ${DCSERVO_PYTHON_INTERPRETER} ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/pip_work ${PROJECT_BINARY_DIR}-pip)
  set_tests_properties(package.pip PROPERTIES LABELS "package;pip" TIMEOUT 900 RUN_SERIAL TRUE)
endif()
