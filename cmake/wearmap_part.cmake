# wearmap_part(NAME DEPS...) : static library wearmap_NAME from src/NAME/*.cpp,
# public headers in include/wearmap/NAME/, linked to the given dependencies.
function(wearmap_part name)
  cmake_parse_arguments(P "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT srcs)  # a part whose sources have not landed yet still links
    set(srcs ${CMAKE_CURRENT_BINARY_DIR}/empty_${name}.cpp)
    file(WRITE ${srcs} "namespace wearmap {}\n")
  endif()
  add_library(wearmap_${name} STATIC ${srcs})
  target_include_directories(wearmap_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(wearmap_${name} PUBLIC Eigen3::Eigen ${P_PUBLIC} PRIVATE ${P_PRIVATE})
endfunction()
