cmake_minimum_required(VERSION 3.25)
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/VERSION" DCSERVO_VERSION)
string(STRIP "${DCSERVO_VERSION}" DCSERVO_VERSION)
project(dcservo VERSION ${DCSERVO_VERSION} LANGUAGES CXX)

set(DCSERVO_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(DCSERVO_TOP_LEVEL ON)
endif()
option(DCSERVO_BUILD_TESTS "Build the tests" ${DCSERVO_TOP_LEVEL})
option(DCSERVO_BUILD_APPS "Build the dcservo library and command-line tool (needs toml++, CLI11, nlohmann-json)" ON)
option(DCSERVO_BUILD_PYTHON "Build the Python module (needs pybind11)" ${DCSERVO_TOP_LEVEL})
option(DCSERVO_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${DCSERVO_TOP_LEVEL})
option(DCSERVO_BUILD_EXAMPLES "Build the paired examples" ${DCSERVO_TOP_LEVEL})
option(DCSERVO_BUILD_FUZZERS "Build libFuzzer harnesses (clang only)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# The shared edge library's ABI version: before 1.0 every minor version may
# change the interface (CHANGELOG.md), so the SONAME carries MAJOR.MINOR
# (libdcservo.so.0.2, Debian package libdcservo0.2); from 1.0 on, MAJOR.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(DCSERVO_SOVERSION "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
else()
  set(DCSERVO_SOVERSION "${PROJECT_VERSION_MAJOR}")
endif()
# dcservo_install_rpath(TARGET DIR): an installed TARGET in <prefix>/DIR finds
# libdcservo through $ORIGIN, unless the library directory is one the dynamic
# linker searches anyway (/usr/lib/<triplet>: no RPATH in the .debs).
function(dcservo_install_rpath target dir)
  if(NOT "${CMAKE_INSTALL_FULL_LIBDIR}" IN_LIST CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES)
    file(RELATIVE_PATH rel "${CMAKE_INSTALL_PREFIX}/${dir}" "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}")
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN/${rel}")
  endif()
endfunction()

if(DCSERVO_BUILD_APPS)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
else()
  find_package(Eigen3 3.3 NO_MODULE)
endif()
include(cmake/dcservoPythonDir.cmake)

# --- numeric core: header-only, no I/O, the C++ standard library only -------
add_library(dcservo_core INTERFACE)
add_library(dcservo::core ALIAS dcservo_core)
target_include_directories(dcservo_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dcservo_core INTERFACE cxx_std_20)
set_target_properties(dcservo_core PROPERTIES EXPORT_NAME core)
install(TARGETS dcservo_core EXPORT dcservoCoreTargets COMPONENT dev)

# --- the LQR gain design (continuous_riccati.hpp, config time): core + Eigen --
if(TARGET Eigen3::Eigen)
  add_library(dcservo_riccati INTERFACE)
  add_library(dcservo::riccati ALIAS dcservo_riccati)
  target_link_libraries(dcservo_riccati INTERFACE dcservo_core Eigen3::Eigen)
  set_target_properties(dcservo_riccati PROPERTIES EXPORT_NAME riccati)
  install(TARGETS dcservo_riccati EXPORT dcservoRiccatiTargets COMPONENT dev)
endif()

set(DCSERVO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wno-restrict)

install(DIRECTORY include/dcservo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)

if(DCSERVO_BUILD_APPS)
  add_subdirectory(src)
endif()

foreach(export IN ITEMS dcservoCoreTargets dcservoRiccatiTargets dcservoTargets dcservoLabTargets)
  if(export STREQUAL "dcservoCoreTargets" OR (export STREQUAL "dcservoRiccatiTargets" AND TARGET dcservo_riccati)
     OR (export MATCHES "^dcservo(Lab)?Targets$" AND DCSERVO_BUILD_APPS))
    install(EXPORT ${export} NAMESPACE dcservo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dcservo COMPONENT dev)
  endif()
endforeach()
configure_package_config_file(cmake/dcservoConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dcservoConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dcservo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dcservoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dcservoConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/dcservoConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dcservo COMPONENT dev)

if(DCSERVO_BUILD_TESTS)
  enable_testing()
endif()
if(DCSERVO_BUILD_PYTHON AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt")
  add_subdirectory(python)
endif()
if(DCSERVO_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
if(DCSERVO_BUILD_APPS AND DCSERVO_BUILD_EXAMPLES AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt")
  add_subdirectory(examples)
endif()
if(DCSERVO_BUILD_APPS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/firmware/arduino/simavr/CMakeLists.txt")
  add_subdirectory(firmware/arduino/simavr)
endif()
if(DCSERVO_BUILD_FUZZERS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt")
  add_subdirectory(fuzz)
endif()
if(DCSERVO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
include(cmake/dcservoPackaging.cmake)
