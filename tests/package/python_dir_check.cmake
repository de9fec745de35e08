cmake_minimum_required(VERSION 3.25)
# cmake/dcservoPythonDir.cmake picks, for the prefixes Debian's interpreter
# searches (/usr, /usr/local), a folder that is on its sys.path, so an
# installed package imports without PYTHONPATH. Input (-D): PYTHON.
foreach(prefix /usr /usr/local)
  unset(DCSERVO_INSTALL_PYTHONDIR)
  unset(DCSERVO_INSTALL_PYTHONDIR CACHE)
  set(CMAKE_INSTALL_PREFIX "${prefix}")
  set(DCSERVO_PYTHON_INTERPRETER "${PYTHON}")
  include("${CMAKE_CURRENT_LIST_DIR}/../../cmake/dcservoPythonDir.cmake")
  execute_process(COMMAND "${PYTHON}" -c "import sys; print('\\n'.join(sys.path))" OUTPUT_VARIABLE path)
  string(REPLACE "\n" ";" path "${path}")
  if(NOT "${prefix}/${DCSERVO_INSTALL_PYTHONDIR}" IN_LIST path)
    message(FATAL_ERROR "${prefix}/${DCSERVO_INSTALL_PYTHONDIR} is not on ${PYTHON}'s sys.path: ${path}")
  endif()
endforeach()
