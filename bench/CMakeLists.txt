# Google Benchmark programs: bench/bench_*.cpp -> one executable each (not run by ctest).
file(GLOB bsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bsrcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE wearmap::wearmap benchmark::benchmark Threads::Threads)
  target_compile_definitions(${name} PRIVATE WEARMAP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
endforeach()
