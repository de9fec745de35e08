# The simavr harness of the Arduino sketch (avr_board_harness.cpp); built only
# when pkg-config finds simavr (Debian libsimavr-dev). scripts/test.d/boards.sh uses it.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(SIMAVR QUIET IMPORTED_TARGET simavr)
endif()
if(SIMAVR_FOUND)
  add_executable(avr_board_harness avr_board_harness.cpp)
  target_link_libraries(avr_board_harness PRIVATE dcservo PkgConfig::SIMAVR elf)
  set_target_properties(avr_board_harness PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
else()
  message(STATUS "simavr not found: avr_board_harness is not built")
endif()
