# find_package(dcservo REQUIRED COMPONENTS ${DCSERVO_COMPONENTS}) only: run
# with a component that cannot be loaded, to see the message say why.
cmake_minimum_required(VERSION 3.25)
project(dcservo_missing LANGUAGES NONE)
find_package(dcservo REQUIRED CONFIG COMPONENTS ${DCSERVO_COMPONENTS})
