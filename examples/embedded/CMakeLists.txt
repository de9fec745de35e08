# examples/embedded — the adaptive SMC + RLS on a Cortex-M4F (its own project).
#   Firmware: cmake -S examples/embedded -B build-embedded-arm -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake
#   Host:     cmake -S examples/embedded -B build-embedded-host     (same loop in float, for comparison)
# scripts/test.d/embedded.sh builds both, checks the image for allocators, runs QEMU, compares.
# servo_pil.elf (pil.cpp): processor in the loop against `dcservo virtual-motor --lockstep
# --listen tcp://…`, run by scripts/test.d/boards.sh.
cmake_minimum_required(VERSION 3.25)
project(dcservo_embedded CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(DCSERVO_INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/../../include")
# Same arithmetic on both sides: no fused multiply-add contraction.
set(DCSERVO_EMBEDDED_FLAGS -Wall -Wextra -ffp-contract=off)

if(CMAKE_CROSSCOMPILING)
  add_executable(servo_firmware firmware.cpp)
  set_target_properties(servo_firmware PROPERTIES SUFFIX ".elf")
  target_include_directories(servo_firmware PRIVATE "${DCSERVO_INCLUDE}")
  target_compile_options(servo_firmware PRIVATE ${DCSERVO_EMBEDDED_FLAGS} -O2)
  target_link_options(servo_firmware PRIVATE -nostartfiles
    -T "${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld" -Wl,-Map=servo_firmware.map)
  target_link_libraries(servo_firmware PRIVATE m)
  # Processor in the loop (pil.cpp): the controller on the board, the plant over UART0.
  add_executable(servo_pil pil.cpp)
  set_target_properties(servo_pil PROPERTIES SUFFIX ".elf")
  target_include_directories(servo_pil PRIVATE "${DCSERVO_INCLUDE}")
  target_compile_options(servo_pil PRIVATE ${DCSERVO_EMBEDDED_FLAGS} -O2)
  target_link_options(servo_pil PRIVATE -nostartfiles
    -T "${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld" -Wl,-Map=servo_pil.map)
  target_link_libraries(servo_pil PRIVATE m)
  add_custom_command(TARGET servo_firmware POST_BUILD
    COMMAND ${CMAKE_SIZE} --format=berkeley $<TARGET_FILE:servo_firmware>
    COMMENT "text/data/bss of servo_firmware.elf")
else()
  add_executable(servo_pil_host pil_host.cpp)
  target_include_directories(servo_pil_host PRIVATE "${DCSERVO_INCLUDE}")
  target_compile_options(servo_pil_host PRIVATE ${DCSERVO_EMBEDDED_FLAGS} -O2)
  add_executable(servo_host host.cpp)
  target_include_directories(servo_host PRIVATE "${DCSERVO_INCLUDE}")
  target_compile_options(servo_host PRIVATE ${DCSERVO_EMBEDDED_FLAGS} -O2)
endif()
