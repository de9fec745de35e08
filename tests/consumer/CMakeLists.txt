# A tiny project that uses an installed dcservo through find_package, as a
# user's project would: first the header-only core alone (COMPONENTS core, no
# Eigen), then the library, then the lab library (COMPONENTS lab: NLopt). Configured and built by tests/cmake/consumer.cmake.
cmake_minimum_required(VERSION 3.25)
project(dcservo_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(dcservo REQUIRED CONFIG COMPONENTS core)
add_executable(core_only core_only.cpp)
target_link_libraries(core_only PRIVATE dcservo::core)

find_package(dcservo REQUIRED CONFIG COMPONENTS io)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dcservo::dcservo)

find_package(dcservo REQUIRED CONFIG COMPONENTS lab)
add_executable(lab lab.cpp)
target_link_libraries(lab PRIVATE dcservo::lab)
