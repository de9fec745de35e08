# Every tests/**/<name>_test.cpp is one GoogleTest executable, registered with CTest.
# The folders mirror include/dcservo/: the core's tests at the top, an edge
# folder's (scenario/, run/, sweep/, lab/, os/, ...) in the folder of that name,
# the real-time edge's in rt/, the application's in cli/.
# Tests of the numeric core link only dcservo::core; the rest link dcservo::lab
# (the lab workflow, src/lab) and through it dcservo::dcservo.
find_package(GTest REQUIRED)
include(GoogleTest)

set(DCSERVO_REAL_TIME_TESTS rt_test)
file(GLOB_RECURSE DCSERVO_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
foreach(source IN LISTS DCSERVO_TEST_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")  # test_files.hpp
  if(name STREQUAL "core_preconditions_test")
    # The core's asserts, compiled in (-UNDEBUG after the build type's -DNDEBUG), in a program
    # of this source, the core headers and GoogleTest only (the test's first comment: one definition rule).
    set_source_files_properties("${source}" PROPERTIES COMPILE_OPTIONS -UNDEBUG)
    target_link_libraries(${name} PRIVATE dcservo::core)
  elseif(TARGET dcservo)
    target_link_libraries(${name} PRIVATE dcservo::lab)
  elseif(TARGET dcservo_riccati)
    target_link_libraries(${name} PRIVATE dcservo::riccati)
  else()
    target_link_libraries(${name} PRIVATE dcservo::core)
  endif()
  target_compile_options(${name} PRIVATE ${DCSERVO_WARNINGS} -Wno-conversion -Wno-float-conversion)
  target_compile_definitions(${name} PRIVATE
    DCSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DCSERVO_BINARY_DIR="${PROJECT_BINARY_DIR}"
    DCSERVO_CLI="$<TARGET_FILE:dcservo_cli>")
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
