# DCSERVO_INSTALL_PYTHONDIR: where `cmake --install` puts the Python package
# `dcservo` (pure Python + the compiled module), relative to the prefix.
# Default: the first directory on the interpreter's sys.path that lies under
# CMAKE_INSTALL_PREFIX (Debian: /usr -> lib/python3/dist-packages,
# /usr/local -> lib/python3.11/dist-packages; a venv -> its site-packages), so
# the installed package imports without PYTHONPATH. If none does, the
# interpreter's own layout for that prefix (lib/python3.X/site-packages).
if(NOT DEFINED DCSERVO_PYTHON_INTERPRETER)
  set(DCSERVO_PYTHON_INTERPRETER /usr/bin/python3)
endif()
if(NOT DEFINED DCSERVO_INSTALL_PYTHONDIR)
  set(_dcservo_py [=[
import os, sys, sysconfig
prefix = os.path.realpath(sys.argv[1])
for d in sys.path:
    rel = os.path.relpath(os.path.realpath(d), prefix) if d else ".."
    if rel.startswith("lib") and rel.endswith(("dist-packages", "site-packages")):
        print(rel); break
else:
    print("!" + os.path.relpath(sysconfig.get_path("platlib", "posix_prefix", vars={"platbase": prefix, "base": prefix}), prefix))
]=])
  execute_process(COMMAND "${DCSERVO_PYTHON_INTERPRETER}" -c "${_dcservo_py}" "${CMAKE_INSTALL_PREFIX}"
    OUTPUT_VARIABLE _dcservo_pydir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _dcservo_rc)
  if(NOT _dcservo_rc EQUAL 0 OR _dcservo_pydir STREQUAL "")
    set(_dcservo_pydir "!lib/python3/dist-packages")
  endif()
  if(_dcservo_pydir MATCHES "^!(.*)")
    set(_dcservo_pydir "${CMAKE_MATCH_1}")
    message(STATUS "dcservo: ${CMAKE_INSTALL_PREFIX}/${_dcservo_pydir} is not on ${DCSERVO_PYTHON_INTERPRETER}'s "
                   "sys.path; after installing, set PYTHONPATH to it (or install under /usr, /usr/local or a venv)")
  endif()
  set(DCSERVO_INSTALL_PYTHONDIR "${_dcservo_pydir}" CACHE STRING
      "Install folder of the Python package dcservo, relative to the prefix")
endif()
message(STATUS "dcservo: Python package installs into <prefix>/${DCSERVO_INSTALL_PYTHONDIR}")
