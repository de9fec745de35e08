# pkg-config files and the Debian packages (CPack), included at the end of the
# top-level CMakeLists.txt. docs/packaging.md explains the choices.
#   dcservo.pc      the header-only core (no dependency)
#   dcservo-io.pc   the edge library libdcservo: core + Eigen, nlohmann_json
#                   (its headers use them); toml++ and libsodium are linked into
#                   the shared library (its DT_NEEDED), or listed in Requires when
#                   the library is static, so `pkg-config --libs dcservo-io` links.
#   dcservo-lab.pc  the lab library libdcservo_lab.a (always static): dcservo-io
#                   + toml++ and NLopt, the tuner's optimiser.
# `cpack -G DEB` in a build configured with -DCMAKE_INSTALL_PREFIX=/usr writes
# one .deb per install component (scripts/test.d/packages.sh):
#   dcservo                  tool     bin/dcservo, share/dcservo (scenarios, the example motor)
#   libdcservo<SOVERSION>    lib      libdcservo.so.<SOVERSION>
#   libdcservo-dev           dev      headers, libdcservo.so, libdcservo_lab.a, CMake and pkg-config files
#   python3-dcservo          python   the Python package (pure Python + dcservo._dcservo)
set(_pc_dir "${CMAKE_CURRENT_BINARY_DIR}/pkgconfig")
# ${pcfiledir} is <prefix>/<libdir>/pkgconfig: one ".." per component of libdir, one for pkgconfig.
set(_pc_up "\${pcfiledir}/..")
string(REPLACE "/" ";" _libdir_parts "${CMAKE_INSTALL_LIBDIR}")
foreach(_part IN LISTS _libdir_parts)
  if(NOT _part STREQUAL "")
    string(APPEND _pc_up "/..")
  endif()
endforeach()
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(_pc_up "${CMAKE_INSTALL_PREFIX}")
endif()
set(_pc_head "prefix=${_pc_up}\nincludedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}\nlibdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}\n\n")
file(WRITE "${_pc_dir}/dcservo.pc"
  "${_pc_head}Name: dcservo\nDescription: dcservo header-only numeric core (adaptive position control of DC motors)\n"
  "Version: ${PROJECT_VERSION}\nCflags: -I\${includedir} -std=c++20\n")
if(DCSERVO_BUILD_APPS)
  if(DCSERVO_SHARED_LIBS)
    set(_pc_io "Requires: dcservo = ${PROJECT_VERSION}, eigen3, nlohmann_json\nLibs: -L\${libdir} -ldcservo\n")
  else()
    # A static libdcservo.a: everything it calls is on the link line.
    set(_pc_io "Requires: dcservo = ${PROJECT_VERSION}, eigen3, nlohmann_json, tomlplusplus, libsodium\nLibs: -L\${libdir} -ldcservo\n")
  endif()
  file(WRITE "${_pc_dir}/dcservo-io.pc"
    "${_pc_head}Name: dcservo-io\nDescription: dcservo scenario files, simulation and results\n"
    "Version: ${PROJECT_VERSION}\n${_pc_io}")
  file(WRITE "${_pc_dir}/dcservo-lab.pc"
    "${_pc_head}Name: dcservo-lab\nDescription: dcservo logs, excitation, identification and tuning\n"
    "Version: ${PROJECT_VERSION}\nRequires: dcservo-io = ${PROJECT_VERSION}, tomlplusplus, nlopt\nLibs: -L\${libdir} -ldcservo_lab\n")
endif()
install(DIRECTORY "${_pc_dir}/" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev FILES_MATCHING PATTERN "*.pc")

# --- Debian packages ----------------------------------------------------------
# The maintainer field: the project's contact address (docs/packaging.md);
# a downstream packager sets their own with -DDCSERVO_DEB_MAINTAINER=...
set(DCSERVO_DEB_MAINTAINER "the dcservo developers <dcservo@users.noreply.github.com>" CACHE STRING
    "Maintainer field of the Debian packages")
set(DCSERVO_DEB_REVISION 1 CACHE STRING "Debian revision of the packages (version <upstream>-<revision>)")
set(_deb_lib "libdcservo${DCSERVO_SOVERSION}")
set(_deb_version "${PROJECT_VERSION}-${DCSERVO_DEB_REVISION}")
set(_deb_components tool lib dev)
set(_deb_names dcservo ${_deb_lib} libdcservo-dev)
if(TARGET dcservo_python)
  list(APPEND _deb_components python)
  list(APPEND _deb_names python3-dcservo)
endif()

# /usr/share/doc/<package>/copyright (machine-readable format, from LICENSE) and
# changelog.Debian.gz (gzip -9n: no time stamp) for every package.
set(_doc_dir "${CMAKE_CURRENT_BINARY_DIR}/debian-doc")
file(READ "${PROJECT_SOURCE_DIR}/LICENSE" _license)
string(REGEX REPLACE "^BSD 3-Clause License\n\n" "" _license "${_license}")
string(REGEX MATCH "Copyright \\(c\\) ([^\n]+)" _ "${_license}")
set(_copyright_holder "${CMAKE_MATCH_1}")
string(REGEX REPLACE "^Copyright[^\n]*\n" "" _license "${_license}")
string(STRIP "${_license}" _license)
string(REGEX REPLACE "\n\n" "\n.\n" _license "${_license}")
string(REGEX REPLACE "\n" "\n " _license "${_license}")
file(WRITE "${_doc_dir}/copyright"
  "Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/\n"
  "Upstream-Name: dcservo\nUpstream-Contact: ${DCSERVO_DEB_MAINTAINER}\n\n"
  "Files: *\nCopyright: ${_copyright_holder}\nLicense: BSD-3-Clause\n\n"
  "License: BSD-3-Clause\n ${_license}\n")
string(TIMESTAMP _deb_date "%a, %d %b %Y %H:%M:%S +0000" UTC)  # honours SOURCE_DATE_EPOCH
list(LENGTH _deb_components _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE ${_last})
  list(GET _deb_components ${_i} _comp)
  list(GET _deb_names ${_i} _name)
  string(TOUPPER "${_comp}" _COMP)
  set(CPACK_DEBIAN_${_COMP}_PACKAGE_NAME "${_name}")
  file(WRITE "${_doc_dir}/${_name}/changelog.Debian"
    "${_name} (${_deb_version}) unstable; urgency=medium\n\n"
    "  * dcservo ${PROJECT_VERSION}, packaged with CPack from the upstream tree\n"
    "    (the upstream history is CHANGELOG.md).\n\n"
    " -- ${DCSERVO_DEB_MAINTAINER}  ${_deb_date}\n")
  execute_process(COMMAND gzip -9nf "${_doc_dir}/${_name}/changelog.Debian" RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "gzip -9n of ${_doc_dir}/${_name}/changelog.Debian failed")
  endif()
  install(FILES "${_doc_dir}/copyright" "${_doc_dir}/${_name}/changelog.Debian.gz"
    DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${_name} COMPONENT ${_comp})
  # lintian overrides, each with its reason (docs/packaging.md lists them).
  set(_overrides "# Built from the upstream tree, not uploaded to Debian: no ITP bug to close.\n${_name}: initial-upload-closes-no-bugs\n")
  if(_comp STREQUAL "lib")
    string(APPEND _overrides "# CPack writes postinst/postrm that call ldconfig; the package also has the ldconfig trigger.\n"
                             "${_name}: maintscript-calls-ldconfig *\n")
  endif()
  file(WRITE "${_doc_dir}/${_name}/lintian-overrides" "${_overrides}")
  install(FILES "${_doc_dir}/${_name}/lintian-overrides" DESTINATION ${CMAKE_INSTALL_DATADIR}/lintian/overrides
    RENAME ${_name} COMPONENT ${_comp})
endforeach()

# The manual page of the tool (docs/man/dcservo.1), gzip -9n like the changelogs.
if(DCSERVO_BUILD_APPS)
  configure_file("${PROJECT_SOURCE_DIR}/docs/man/dcservo.1" "${_doc_dir}/man/dcservo.1" COPYONLY)
  execute_process(COMMAND gzip -9nf "${_doc_dir}/man/dcservo.1" RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "gzip -9n of ${_doc_dir}/man/dcservo.1 failed")
  endif()
  install(FILES "${_doc_dir}/man/dcservo.1.gz" DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT tool)
endif()

set(CPACK_PACKAGE_NAME dcservo)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_CONTACT "${DCSERVO_DEB_MAINTAINER}")
set(CPACK_PACKAGE_VENDOR "the dcservo developers")
set(CPACK_PACKAGING_INSTALL_PREFIX "${CMAKE_INSTALL_PREFIX}")
set(CPACK_GENERATOR DEB)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL ${_deb_components})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE "${DCSERVO_DEB_REVISION}")
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# Runtime Depends from the ELF files (dpkg-shlibdeps); libdcservo itself is
# found in the build tree and named by the component dependencies below.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS "${PROJECT_BINARY_DIR}/src")
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)

set(CPACK_COMPONENT_TOOL_DEPENDS lib)
set(CPACK_DEBIAN_TOOL_PACKAGE_SECTION science)
set(CPACK_DEBIAN_TOOL_PACKAGE_RECOMMENDS "python3-dcservo (= ${_deb_version}), python3-matplotlib")
set(CPACK_COMPONENT_TOOL_DESCRIPTION "adaptive position control of DC motors, simulated
dcservo simulates an RLS estimator with one forgetting factor per parameter
feeding a sliding mode position controller with a self-tuning switching gain,
against PID, LQR and fixed-gain sliding mode control, on a QUBE-Servo 2 model.

This package holds the command-line tool dcservo (run, paper, sweep, excite,
identify, tune, rt) and the scenario files. The figures of `dcservo paper`
need python3-dcservo and python3-matplotlib.")

set(CPACK_DEBIAN_LIB_PACKAGE_SECTION libs)
# DEBIAN/shlibs ("libdcservo 0.2 libdcservo0.2 (>= 0.2.0-1)"; only the library has a SONAME)
# and the ldconfig trigger of a shared library package.
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS_POLICY ">=")
file(WRITE "${_doc_dir}/triggers" "activate-noawait ldconfig\n")
set(CPACK_DEBIAN_LIB_PACKAGE_CONTROL_EXTRA "${_doc_dir}/triggers")
set(CPACK_COMPONENT_LIB_DESCRIPTION "adaptive position control of DC motors - shared library
dcservo simulates an RLS estimator with one forgetting factor per parameter
feeding a sliding mode position controller with a self-tuning switching gain.

This package holds libdcservo: scenario files, simulation, results,
sweeps and the real-time edge.")

set(CPACK_COMPONENT_DEV_DEPENDS lib)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# The CMake package (dcservoConfig.cmake), dcservo-io.pc and dcservo-lab.pc need these headers and
# libraries (libnlopt-cxx-dev for the static lab library, libdcservo_lab.a).
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev, nlohmann-json3-dev, libtomlplusplus-dev, libnlopt-cxx-dev")
set(CPACK_DEBIAN_DEV_PACKAGE_SUGGESTS "pkg-config, cmake")
set(CPACK_COMPONENT_DEV_DESCRIPTION "adaptive position control of DC motors - development files
dcservo simulates an RLS estimator with one forgetting factor per parameter
feeding a sliding mode position controller with a self-tuning switching gain.

This package holds the headers (the header-only numeric core and the
library's interface), the static lab library libdcservo_lab.a (logs,
identification, tuning), the CMake package (find_package(dcservo)) and the
pkg-config files dcservo.pc, dcservo-io.pc and dcservo-lab.pc.")

if(TARGET dcservo_python)
  execute_process(COMMAND "${DCSERVO_PYTHON_EXECUTABLE}" -c "import sys; print('%d.%d' % sys.version_info[:2], '%d.%d' % (sys.version_info[0], sys.version_info[1] + 1))"
    OUTPUT_VARIABLE _py OUTPUT_STRIP_TRAILING_WHITESPACE)
  separate_arguments(_py UNIX_COMMAND "${_py}")
  list(GET _py 0 _py_this)
  list(GET _py 1 _py_next)
  set(CPACK_COMPONENT_PYTHON_DEPENDS lib tool)
  set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
  # The compiled module is built for one interpreter version (its file name carries the ABI tag).
  set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "python3 (>= ${_py_this}), python3 (<< ${_py_next}), python3-numpy")
  set(CPACK_DEBIAN_PYTHON_PACKAGE_RECOMMENDS "python3-matplotlib, python3-pandas")
  set(CPACK_DEBIAN_PYTHON_PACKAGE_SUGGESTS "python3-distributed, python3-scipy")
  set(CPACK_COMPONENT_PYTHON_DESCRIPTION "adaptive position control of DC motors - Python 3 module
dcservo simulates an RLS estimator with one forgetting factor per parameter
feeding a sliding mode position controller with a self-tuning switching gain.

This package holds the Python 3 module dcservo: runs with NumPy results,
step-level controllers, plots, sweeps, identification and tuning.")
endif()
include(CPack)
