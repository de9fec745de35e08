# Paired examples (C++ and Python), each run as a CTest test writing into the
# build tree. examples/embedded/ is its own project (see its CMakeLists.txt).
set(DCSERVO_EXAMPLE_OUT "${CMAKE_CURRENT_BINARY_DIR}/out")

add_executable(example_01_simulate_paper_case 01_simulate_paper_case.cpp)
target_link_libraries(example_01_simulate_paper_case PRIVATE dcservo::dcservo)
add_executable(example_02_your_own_loop 02_your_own_loop.cpp)
target_link_libraries(example_02_your_own_loop PRIVATE dcservo::core)  # header-only core: no I/O
add_executable(example_03_compare_controllers 03_compare_controllers.cpp)
target_link_libraries(example_03_compare_controllers PRIVATE dcservo::dcservo)
add_executable(example_04_geared_motor 04_geared_motor.cpp)
target_link_libraries(example_04_geared_motor PRIVATE dcservo::lab)  # excitation, identification: the lab library
foreach(t example_01_simulate_paper_case example_02_your_own_loop example_03_compare_controllers example_04_geared_motor)
  target_compile_options(${t} PRIVATE ${DCSERVO_WARNINGS})
  target_compile_definitions(${t} PRIVATE DCSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

if(DCSERVO_BUILD_TESTS)
  add_test(NAME example.01_simulate_paper_case.cpp
    COMMAND example_01_simulate_paper_case --out "${DCSERVO_EXAMPLE_OUT}/01_cpp")
  add_test(NAME example.02_your_own_loop.cpp COMMAND example_02_your_own_loop)
  add_test(NAME example.03_compare_controllers.cpp
    COMMAND example_03_compare_controllers --out "${DCSERVO_EXAMPLE_OUT}/03_cpp")
  set_tests_properties(example.03_compare_controllers.cpp PROPERTIES
    ENVIRONMENT "DCSERVO_PYTHON_PATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME example.04_geared_motor.cpp COMMAND example_04_geared_motor)

  if(TARGET dcservo_python)
    set(_args_01 --out "${DCSERVO_EXAMPLE_OUT}/01_py")
    set(_args_02)
    set(_args_03 --out "${DCSERVO_EXAMPLE_OUT}/03_py")
    set(_args_04)
    foreach(n 01 02 03 04)
      file(GLOB _py "${CMAKE_CURRENT_SOURCE_DIR}/${n}_*.py")
      get_filename_component(name "${_py}" NAME_WE)
      add_test(NAME example.${name}.py
        COMMAND ${DCSERVO_PYTHON_EXECUTABLE} "${_py}" ${_args_${n}}
        WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
      set_tests_properties(example.${name}.py PROPERTIES
        ENVIRONMENT "PYTHONPATH=${DCSERVO_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
    endforeach()
  endif()
endif()
