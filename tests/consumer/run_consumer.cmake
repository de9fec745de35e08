# Installs the current build into a fresh prefix, then configures, builds and
# runs tests/consumer against it with find_package(dcservo): the core alone
# (COMPONENTS core, no Eigen), the library and the lab library; checks that a component that
# cannot be loaded says what is missing, that pkg-config's dcservo.pc builds
# the umbrella header alone, and that the installed Python package imports.
# Then a consumer built with nothing but `pkg-config --cflags --libs dcservo-io`
# (and one with dcservo-lab) links and runs, and the shared library exports
# dcservo's names only and does not need NLopt (the lab library's alone).
# Inputs (-D): BUILD_DIR, SOURCE_DIR (tests/consumer), WORK_DIR, GENERATOR,
# PYTHON, PYTHONDIR (relative to the prefix; empty: no Python module), LIBDIR,
# LIBRARY_ARCHITECTURE (the multiarch triplet: tests/consumer/missing enables no
# language, so CMake would not look in /usr/lib/<triplet>/cmake by itself).
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer.cmake needs -D${var}=...")
  endif()
endforeach()
set(prefix "${WORK_DIR}/prefix")
set(consumer_build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

step(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(required bin/dcservo include/dcservo/dc_motor.hpp)
  if(NOT EXISTS "${prefix}/${required}")
    message(FATAL_ERROR "cmake --install did not put ${required} under the prefix")
  endif()
endforeach()
file(GLOB_RECURSE config "${prefix}/*/dcservoConfig.cmake")
if(NOT config)
  message(FATAL_ERROR "no dcservoConfig.cmake under ${prefix}")
endif()
set(generator_args)
if(GENERATOR)
  set(generator_args -G "${GENERATOR}")
endif()
step(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${consumer_build}" ${generator_args}
     -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}"
     "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}"
     "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
step(${CMAKE_COMMAND} --build "${consumer_build}")
step("${consumer_build}/core_only")
step("${consumer_build}/consumer")
step("${consumer_build}/lab")
step("${prefix}/bin/dcservo" --version)

# A component that cannot be loaded: the message names it and what it needs.
function(expect_missing components extra expected)
  execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}/missing" -B "${WORK_DIR}/missing"
                  "-DCMAKE_PREFIX_PATH=${prefix}" "-DDCSERVO_COMPONENTS=${components}" ${extra}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  file(REMOVE_RECURSE "${WORK_DIR}/missing")
  if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "${expected}")
    message(FATAL_ERROR "find_package(dcservo COMPONENTS ${components}) should fail with '${expected}':\n${out}\n${err}")
  endif()
endfunction()
expect_missing("riccati" "-DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=TRUE" "riccati: needs Eigen3 \\(Debian: libeigen3-dev\\)")
expect_missing("io" "-DCMAKE_DISABLE_FIND_PACKAGE_tomlplusplus=TRUE" "io: needs tomlplusplus")
# lab needs io, whose toml++ is found under /usr/lib/<triplet>/cmake: the triplet is given.
expect_missing("lab" "-DCMAKE_DISABLE_FIND_PACKAGE_NLopt=TRUE;-DCMAKE_LIBRARY_ARCHITECTURE=${LIBRARY_ARCHITECTURE}"
               "lab: needs NLopt \\(Debian: libnlopt-cxx-dev\\)")
expect_missing("gui" "" "gui: unknown component")

# `pkg-config --cflags --libs MODULE`, split into a list in OUT; a failure stops the test.
function(pkg_config_flags module out)
  execute_process(COMMAND ${PKG_CONFIG} --cflags --libs ${module} OUTPUT_VARIABLE flags
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pkg-config --cflags --libs ${module} failed:\n${err}")
  endif()
  separate_arguments(flags UNIX_COMMAND "${flags}")
  set(${out} "${flags}" PARENT_SCOPE)
endfunction()

# pkg-config: the core's flags alone build the umbrella header.
find_program(PKG_CONFIG pkg-config)
if(PKG_CONFIG)
  set(ENV{PKG_CONFIG_PATH} "${prefix}/${LIBDIR}/pkgconfig")
  execute_process(COMMAND ${PKG_CONFIG} --cflags dcservo OUTPUT_VARIABLE cflags OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE rc)
  set(include_dir "")
  if(cflags MATCHES "-I([^ ]+)")
    file(REAL_PATH "${CMAKE_MATCH_1}" include_dir)
  endif()
  file(REAL_PATH "${prefix}/include" expected_include)
  if(NOT rc EQUAL 0 OR NOT include_dir STREQUAL expected_include)
    message(FATAL_ERROR "pkg-config --cflags dcservo gave '${cflags}', not -I${expected_include}")
  endif()
  separate_arguments(cflags UNIX_COMMAND "${cflags}")
  step(${CXX_LAUNCHER} ${CXX_COMPILER} ${cflags} -O1 "${SOURCE_DIR}/core_only.cpp" -o "${WORK_DIR}/core_only_pc")
  step("${WORK_DIR}/core_only_pc")
  # The library with nothing but pkg-config's flags: `g++ main.cpp $(pkg-config --cflags --libs dcservo-io)`.
  pkg_config_flags(dcservo-io io_flags)
  step(${CXX_LAUNCHER} ${CXX_COMPILER} -O1 "${SOURCE_DIR}/main.cpp" ${io_flags} -o "${WORK_DIR}/consumer_pc")
  # A prefix outside the linker's search path: the consumer finds libdcservo.so.* like any user's program would.
  set(ENV{LD_LIBRARY_PATH} "${prefix}/${LIBDIR}")
  step("${WORK_DIR}/consumer_pc")
  pkg_config_flags(dcservo-lab lab_flags)
  step(${CXX_LAUNCHER} ${CXX_COMPILER} -O1 "${SOURCE_DIR}/lab.cpp" ${lab_flags} -o "${WORK_DIR}/lab_pc")
  step("${WORK_DIR}/lab_pc")
  unset(ENV{LD_LIBRARY_PATH})
endif()

# The shared library exports dcservo's names only (cmake/dcservo.map): not toml++'s, NLopt's or nlohmann's.
file(GLOB shared_lib "${prefix}/${LIBDIR}/libdcservo.so.*.*")
find_program(NM nm)
if(shared_lib AND NM)
  list(GET shared_lib 0 shared_lib)
  execute_process(COMMAND ${NM} -DC --defined-only ${shared_lib} COMMAND grep -E "toml::|nlopt|nlohmann::"
                  COMMAND grep -v "dcservo::" OUTPUT_VARIABLE leaked)
  execute_process(COMMAND ${NM} -DC --defined-only ${shared_lib} COMMAND grep -c "dcservo::io::run_scenario"
                  OUTPUT_VARIABLE api OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT leaked STREQUAL "" OR NOT api GREATER 0)
    string(SUBSTRING "${leaked}" 0 1000 leaked)
    message(FATAL_ERROR "libdcservo exports names outside dcservo (or not io::run_scenario: ${api}):\n${leaked}")
  endif()
endif()
# NLopt is the lab library's dependency: libdcservo.so needs no libnlopt (its DT_NEEDED), the tool does.
find_program(READELF readelf)
if(shared_lib AND READELF)
  execute_process(COMMAND ${READELF} -d ${shared_lib} OUTPUT_VARIABLE needed RESULT_VARIABLE rc)
  execute_process(COMMAND ${READELF} -d "${prefix}/bin/dcservo" OUTPUT_VARIABLE tool_needed)
  if(NOT rc EQUAL 0 OR needed MATCHES "libnlopt" OR NOT needed MATCHES "NEEDED" OR NOT tool_needed MATCHES "libnlopt")
    message(FATAL_ERROR "libdcservo should not need libnlopt and bin/dcservo should:\n${needed}\nbin/dcservo:\n${tool_needed}")
  endif()
endif()

# The Python package: under <prefix>/PYTHONDIR, importable from another folder.
if(PYTHONDIR)
  set(ENV{PYTHONPATH} "${prefix}/${PYTHONDIR}")
  execute_process(COMMAND "${PYTHON}" -c "import dcservo, os; print(dcservo.__file__, dcservo.__version__)"
                  WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^${prefix}/${PYTHONDIR}/dcservo/__init__.py")
    message(FATAL_ERROR "installed Python package not imported from ${prefix}/${PYTHONDIR}:\n${out}\n${err}")
  endif()
endif()
