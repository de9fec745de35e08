# The Python module dcservo._dcservo (pybind11) for Debian's /usr/bin/python3,
# assembled with the pure-Python files into <build>/python/dcservo so that
# PYTHONPATH=<build>/python imports the whole package from the build tree.
if(NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED HINTS /usr/lib/cmake/pybind11)

set(DCSERVO_PYTHON_BUILD_DIR "${CMAKE_CURRENT_BINARY_DIR}" CACHE INTERNAL "PYTHONPATH for the build tree")
set(DCSERVO_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" CACHE INTERNAL "The interpreter the module is built for")
set(_pkg_out "${CMAKE_CURRENT_BINARY_DIR}/dcservo")

file(GLOB _bind_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
pybind11_add_module(dcservo_python MODULE NO_EXTRAS ${_bind_sources})
set_target_properties(dcservo_python PROPERTIES
  OUTPUT_NAME _dcservo
  LIBRARY_OUTPUT_DIRECTORY "${_pkg_out}")
target_link_libraries(dcservo_python PRIVATE dcservo::lab dcservo_commands)
target_compile_options(dcservo_python PRIVATE -Wall -Wextra)
target_compile_definitions(dcservo_python PRIVATE DCSERVO_VERSION="${PROJECT_VERSION}")

# The pure-Python part, copied next to the extension at every build.
file(GLOB _py_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/dcservo/*.py")
set(_py_outputs)
foreach(src IN LISTS _py_sources)
  get_filename_component(name "${src}" NAME)
  add_custom_command(OUTPUT "${_pkg_out}/${name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${src}" "${_pkg_out}/${name}"
    DEPENDS "${src}" VERBATIM)
  list(APPEND _py_outputs "${_pkg_out}/${name}")
endforeach()
add_custom_target(dcservo_python_files ALL DEPENDS ${_py_outputs})
add_dependencies(dcservo_python dcservo_python_files)

dcservo_install_rpath(dcservo_python "${DCSERVO_INSTALL_PYTHONDIR}/dcservo")
install(TARGETS dcservo_python LIBRARY DESTINATION ${DCSERVO_INSTALL_PYTHONDIR}/dcservo COMPONENT python)
