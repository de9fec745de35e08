# Every tests/**/<name>_test.cpp is one GoogleTest executable, registered with CTest.
# The folders mirror include/dcservo/: the core's tests at the top, an edge
# folder's (scenario/, run/, sweep/, lab/, os/, ...) in the folder of that name,
# the real-time edge's in rt/, the application's in cli/.
# Tests of the numeric core link only dcservo::core; the rest link dcservo::lab
# (the lab workflow, src/lab) and through it dcservo::dcservo.
find_package(GTest REQUIRED)
include(GoogleTest)

# The library the tests link (without the applications, what there is of the core).
if(TARGET dcservo)
  set(DCSERVO_TEST_LIBRARY dcservo::lab)
elseif(TARGET dcservo_riccati)
  set(DCSERVO_TEST_LIBRARY dcservo::riccati)
else()
  set(DCSERVO_TEST_LIBRARY dcservo::core)
endif()
# dcservo_test_settings(NAME LIBRARY): what a test program compiles and links with.
function(dcservo_test_settings name library)
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${library})
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")  # test_files.hpp
  target_compile_options(${name} PRIVATE ${DCSERVO_WARNINGS} -Wno-conversion -Wno-float-conversion)
  target_compile_definitions(${name} PRIVATE
    DCSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DCSERVO_BINARY_DIR="${PROJECT_BINARY_DIR}"
    DCSERVO_CLI="$<TARGET_FILE:dcservo_cli>")
endfunction()

# Precompiled headers: each test is one translation unit, and much of its
# compile time went to parsing the same headers again (GoogleTest, the standard
# library, nlohmann/json, the core), 85 times per build and in two builds in CI
# (GCC Release, clang with the sanitizers). dcservo_test_pch, a program of an
# empty source (linked with GoogleTest's main, run by nobody), precompiles
# tests/test_pch.hpp once; every test but core_preconditions_test reuses that
# PCH (REUSE_FROM), which is force-included ahead of the test's own includes.
# REUSE_FROM needs the same compile options, definitions and include folders in
# every target that shares it (dcservo_test_settings), and an executable like
# the tests (-fPIE): a flag that one test alone needs belongs on all or none.
# core_preconditions_test (-UNDEBUG, dcservo::core only) keeps its own parse.
# -DDCSERVO_TEST_PCH=OFF compiles each test without it (e.g. for ccache, which
# caches a compile that uses a PCH only with sloppiness=pch_defines,time_macros).
option(DCSERVO_TEST_PCH "Compile the tests with the precompiled tests/test_pch.hpp" ON)
if(DCSERVO_TEST_PCH)
  add_executable(dcservo_test_pch test_pch.cpp)
  dcservo_test_settings(dcservo_test_pch ${DCSERVO_TEST_LIBRARY})
  target_precompile_headers(dcservo_test_pch PRIVATE test_pch.hpp)
endif()

# dcservo_tests: every test program, as one target for a build of the tests alone
# (scripts/test.d/sanitizers.sh). The Makefile generator builds the targets named
# in one `cmake --build --target a b ...` one after another (.NOTPARALLEL), so 85
# targets of one source each compiled on one core whatever -j said; the
# dependencies of one target build in parallel.
add_custom_target(dcservo_tests)
set(DCSERVO_REAL_TIME_TESTS rt_test)
file(GLOB_RECURSE DCSERVO_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
foreach(source IN LISTS DCSERVO_TEST_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  add_dependencies(dcservo_tests ${name})
  if(name STREQUAL "core_preconditions_test")
    # The core's asserts, compiled in (-UNDEBUG after the build type's -DNDEBUG), in a program
    # of this source, the core headers and GoogleTest only (the test's first comment: one definition rule).
    set_source_files_properties("${source}" PROPERTIES COMPILE_OPTIONS -UNDEBUG)
    dcservo_test_settings(${name} dcservo::core)
  else()
    dcservo_test_settings(${name} ${DCSERVO_TEST_LIBRARY})
    if(DCSERVO_TEST_PCH)
      target_precompile_headers(${name} REUSE_FROM dcservo_test_pch)
    endif()
  endif()
  # Tests that run against the wall clock run alone, so that the other tests
  # do not load the two processes they time.
  set(serial FALSE)
  if(name IN_LIST DCSERVO_REAL_TIME_TESTS)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" DISCOVERY_TIMEOUT 60
                       PROPERTIES RUN_SERIAL ${serial})
endforeach()
# The protocol test checks the MAC's test vector against libsodium's own HMAC-SHA-512.
if(TARGET protocol_test AND TARGET PkgConfig::sodium)
  target_link_libraries(protocol_test PRIVATE PkgConfig::sodium)
endif()

# Further test groups add themselves here (each in its own file under tests/cmake/).
file(GLOB DCSERVO_TEST_GROUPS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake")
foreach(group IN LISTS DCSERVO_TEST_GROUPS)
  include("${group}")
endforeach()
