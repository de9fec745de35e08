# The simavr harness of the Arduino sketch (avr_board_harness.cpp); built only
# when simavr's library and headers are found (Debian libsimavr-dev; found
# directly, since its pkg-config file requires libelf's, which Debian ships
# only in libelf-dev). scripts/test.d/boards.sh uses it.
find_library(SIMAVR_LIBRARY NAMES simavr)
find_path(SIMAVR_INCLUDE_DIR simavr/sim_avr.h)
if(SIMAVR_LIBRARY AND SIMAVR_INCLUDE_DIR)
  add_executable(avr_board_harness avr_board_harness.cpp)
  target_include_directories(avr_board_harness SYSTEM PRIVATE "${SIMAVR_INCLUDE_DIR}" "${SIMAVR_INCLUDE_DIR}/simavr")
  target_link_libraries(avr_board_harness PRIVATE dcservo "${SIMAVR_LIBRARY}")
  set_target_properties(avr_board_harness PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
else()
  message(STATUS "simavr not found: avr_board_harness is not built")
endif()
