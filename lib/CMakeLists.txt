# One static library per module; dependencies follow design.md §2. The decoder
# side (common, mesh, container, codec, decoder) never links CGAL or Eigen.
set(ULTRON_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)

function(ultron_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(ultron_${name} STATIC ${M_SOURCES})
  target_include_directories(ultron_${name} PUBLIC ${ULTRON_INCLUDE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ultron_${name} PUBLIC ${M_DEPS})
endfunction()

foreach(module common mesh sample container net codec decoder metrics tracking encoder)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    if(module MATCHES "^(metrics|tracking|encoder)$" AND NOT ULTRON_ENCODER)
      continue()
    endif()
    add_subdirectory(${module})
  endif()
endforeach()
