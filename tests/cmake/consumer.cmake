# Install + consumer test: `cmake --install` of this build into a temporary
# prefix, then tests/consumer is configured and built against it with
# find_package(dcservo) and run (tests/consumer/run_consumer.cmake).
if(TARGET dcservo_cli)
  add_test(NAME install_consumer
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
      -DGENERATOR=${CMAKE_GENERATOR}
      "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
      "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
      "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
      "-DPYTHON=${DCSERVO_PYTHON_INTERPRETER}"
      "-DLIBDIR=${CMAKE_INSTALL_LIBDIR}"
      "-DLIBRARY_ARCHITECTURE=${CMAKE_LIBRARY_ARCHITECTURE}"
      "-DPYTHONDIR=$<$<TARGET_EXISTS:dcservo_python>:${DCSERVO_INSTALL_PYTHONDIR}>"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 600 LABELS install)
endif()
