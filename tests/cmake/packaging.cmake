# Packaging tests (label "package"): the Python install folder is on the
# interpreter's sys.path, the .deb unpacks and runs, pip installs the module.
add_test(NAME package.python_dir
  COMMAND ${CMAKE_COMMAND} -DPYTHON=${DCSERVO_PYTHON_INTERPRETER} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/python_dir_check.cmake)
set_tests_properties(package.python_dir PROPERTIES LABELS package TIMEOUT 60)
find_program(DCSERVO_DPKG_DEB dpkg-deb)
if(TARGET dcservo_cli AND TARGET dcservo_python AND DCSERVO_DPKG_DEB)
  add_test(NAME package.deb
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_check.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/deb_work)
  set_tests_properties(package.deb PROPERTIES LABELS "package;install" TIMEOUT 300)
endif()
if(TARGET dcservo_python)
  add_test(NAME package.pip
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/pip_check.sh ${DCSERVO_PYTHON_INTERPRETER} ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/pip_work ${PROJECT_BINARY_DIR}-pip)
  set_tests_properties(package.pip PROPERTIES LABELS "package;pip" TIMEOUT 600 RUN_SERIAL TRUE)
endif()
