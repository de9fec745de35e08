# Every public header compiles on its own. One generated translation unit per
# header under include/dcservo/ includes that header alone (twice: the second
# include checks its #pragma once), compiled as part of the build in an object
# library, without the tests' precompiled header, which would otherwise supply
# what a header forgot to include. A header that relies on an include it does
# not name fails the build. The core's headers (include/dcservo/*.hpp) see only
# the core's include paths (dcservo::core, with Eigen for continuous_riccati.hpp
# through dcservo::riccati); the edge folders' see the libraries' (dcservo::lab).
file(GLOB DCSERVO_CORE_HEADERS CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/include"
     "${PROJECT_SOURCE_DIR}/include/dcservo/*.hpp")
file(GLOB_RECURSE DCSERVO_ALL_HEADERS CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/include"
     "${PROJECT_SOURCE_DIR}/include/dcservo/*.hpp")
set(DCSERVO_EDGE_HEADERS ${DCSERVO_ALL_HEADERS})
list(REMOVE_ITEM DCSERVO_EDGE_HEADERS ${DCSERVO_CORE_HEADERS})

# dcservo_header_check(TARGET LIBRARY HEADERS...): the object library TARGET of one source per header.
function(dcservo_header_check target library)
  set(sources "")
  foreach(header IN LISTS ARGN)
    string(REGEX REPLACE "[/.]" "_" stem "${header}")
    set(source "${CMAKE_CURRENT_BINARY_DIR}/header_check/${stem}.cpp")
    file(CONFIGURE OUTPUT "${source}" CONTENT "#include \"${header}\"\n#include \"${header}\"\n" @ONLY)
    list(APPEND sources "${source}")
  endforeach()
  add_library(${target} OBJECT ${sources})
  target_link_libraries(${target} PRIVATE ${library})
  target_compile_options(${target} PRIVATE ${DCSERVO_WARNINGS})
endfunction()

if(TARGET dcservo_riccati)
  dcservo_header_check(dcservo_core_header_check dcservo::riccati ${DCSERVO_CORE_HEADERS})
else()
  list(REMOVE_ITEM DCSERVO_CORE_HEADERS dcservo/continuous_riccati.hpp)
  dcservo_header_check(dcservo_core_header_check dcservo::core ${DCSERVO_CORE_HEADERS})
endif()
if(TARGET dcservo_lab)
  dcservo_header_check(dcservo_edge_header_check dcservo::lab ${DCSERVO_EDGE_HEADERS})
endif()
