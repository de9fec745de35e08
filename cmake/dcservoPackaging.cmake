# pkg-config files and the Debian package (CPack), included at the end of the
# top-level CMakeLists.txt.
#   dcservo.pc      the header-only core (no dependency)
#   dcservo-io.pc   the library: core + libdcservo.a, Eigen, nlohmann_json, toml++
# `cpack -G DEB` in the build folder writes dcservo_<version>_<arch>.deb with
# the files `cmake --install` puts under CMAKE_INSTALL_PREFIX (configure with
# -DCMAKE_INSTALL_PREFIX=/usr for a system package).
set(_pc_dir "${CMAKE_CURRENT_BINARY_DIR}/pkgconfig")
set(_pc_head "prefix=\${pcfiledir}/../..\nincludedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}\nlibdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}\n\n")
file(WRITE "${_pc_dir}/dcservo.pc"
  "${_pc_head}Name: dcservo\nDescription: dcservo header-only numeric core (adaptive position control of DC motors)\n"
  "Version: ${PROJECT_VERSION}\nCflags: -I\${includedir} -std=c++20\n")
if(DCSERVO_BUILD_APPS)
  file(WRITE "${_pc_dir}/dcservo-io.pc"
    "${_pc_head}Name: dcservo-io\nDescription: dcservo scenario files, simulation and results\n"
    "Version: ${PROJECT_VERSION}\nRequires: dcservo = ${PROJECT_VERSION}, eigen3, nlohmann_json\n"
    "Requires.private: tomlplusplus\nLibs: -L\${libdir} -ldcservo\n")
endif()
# The .pc files sit in <libdir>/pkgconfig: ${pcfiledir}/../.. is the prefix only when libdir is one level deep.
string(REGEX MATCHALL "/" _libdir_slashes "${CMAKE_INSTALL_LIBDIR}")
if(_libdir_slashes)
  foreach(pc IN ITEMS dcservo.pc dcservo-io.pc)
    if(EXISTS "${_pc_dir}/${pc}")
      file(READ "${_pc_dir}/${pc}" _text)
      string(REPLACE "prefix=\${pcfiledir}/../.." "prefix=${CMAKE_INSTALL_PREFIX}" _text "${_text}")
      file(WRITE "${_pc_dir}/${pc}" "${_text}")
    endif()
  endforeach()
endif()
install(DIRECTORY "${_pc_dir}/" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig FILES_MATCHING PATTERN "*.pc")

set(CPACK_PACKAGE_NAME dcservo)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_CONTACT "dcservo maintainers <dcservo@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "adaptive position control of DC motors (RLS + self-tuning sliding mode), simulated")
set(CPACK_PACKAGING_INSTALL_PREFIX "${CMAKE_INSTALL_PREFIX}")
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
# The binary links libstdc++, libc and libsodium (the rt link's MAC); the Python package needs NumPy, the figures matplotlib.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.36), libstdc++6 (>= 12), libsodium23, python3 (>= 3.11), python3 (<< 3.12), python3-numpy")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libeigen3-dev, nlohmann-json3-dev, libtomlplusplus-dev")
include(CPack)
