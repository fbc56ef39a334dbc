# One GoogleTest executable per area: tests/<area>/*.cpp -> test_<area>.
find_package(GTest REQUIRED)
include(GoogleTest)
set(WEARMAP_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data CACHE PATH "shared real recordings")
file(GLOB areas LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${areas})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area})
    file(GLOB tsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
    if(tsrcs)
      add_executable(test_${area} ${tsrcs})
      target_link_libraries(test_${area} PRIVATE wearmap::wearmap GTest::gtest GTest::gtest_main Threads::Threads)
      target_compile_definitions(test_${area} PRIVATE
        WEARMAP_SHARED_DATA="${WEARMAP_SHARED_DATA}"
        WEARMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        WEARMAP_CLI="$<TARGET_FILE:wearmap_cli>")
      add_dependencies(test_${area} wearmap_cli)
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
    endif()
    if(area STREQUAL "report")  # an independent decoder of the PNGs wearmap writes (png_read.hpp)
      target_link_libraries(test_report PRIVATE PNG::PNG)
    endif()
  endif()
endforeach()
