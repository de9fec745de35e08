# Every public header compiles on its own. One generated translation unit per
# header under include/dcservo/ includes that header alone (twice: the second
# include checks its #pragma once), compiled as part of the build in an object
# library, without the tests' precompiled header, which would otherwise supply
# what a header forgot to include. A header that relies on an include it does
# not name fails the build. The core's headers (include/dcservo/*.hpp) see the
# core's include paths only (dcservo::core; continuous_riccati.hpp also Eigen's,
# through dcservo::riccati); the edge folders' see the libraries'
# (dcservo::lab, whose include paths also hold src/).
file(GLOB DCSERVO_CORE_HEADERS CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/include"
     "${PROJECT_SOURCE_DIR}/include/dcservo/*.hpp")
file(GLOB_RECURSE DCSERVO_ALL_HEADERS CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/include"
     "${PROJECT_SOURCE_DIR}/include/dcservo/*.hpp")
set(DCSERVO_EDGE_HEADERS ${DCSERVO_ALL_HEADERS})
list(REMOVE_ITEM DCSERVO_EDGE_HEADERS ${DCSERVO_CORE_HEADERS})
set(DCSERVO_RICCATI_HEADERS dcservo/continuous_riccati.hpp)
list(REMOVE_ITEM DCSERVO_CORE_HEADERS ${DCSERVO_RICCATI_HEADERS})

# dcservo_header_check(TARGET LIBRARY HEADERS...): the object library TARGET of one source per
# header, header_check/<header's path>.cpp.
function(dcservo_header_check target library)
  set(sources "")
  foreach(header IN LISTS ARGN)
    set(source "${CMAKE_CURRENT_BINARY_DIR}/header_check/${header}.cpp")
    file(CONFIGURE OUTPUT "${source}" CONTENT "#include \"${header}\"\n#include \"${header}\"\n" @ONLY)
    list(APPEND sources "${source}")
  endforeach()
  add_library(${target} OBJECT ${sources})
  target_link_libraries(${target} PRIVATE ${library})
  target_compile_options(${target} PRIVATE ${DCSERVO_WARNINGS})
endfunction()

dcservo_header_check(dcservo_core_header_check dcservo::core ${DCSERVO_CORE_HEADERS})
if(TARGET dcservo_riccati)
  dcservo_header_check(dcservo_riccati_header_check dcservo::riccati ${DCSERVO_RICCATI_HEADERS})
endif()
if(TARGET dcservo_lab)
  dcservo_header_check(dcservo_edge_header_check dcservo::lab ${DCSERVO_EDGE_HEADERS})
endif()
