# libFuzzer targets, one per parser: fuzz/fuzz_<name>.cpp -> executable fuzz_<name> in bin/fuzz/.
# Built only with -DWEARMAP_FUZZ=ON (flags.cmake instruments the libraries); run by scripts/fuzz.sh.
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_custom_target(fuzz_all)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "fuzz_bag" AND NOT WEARMAP_WITH_ROS)
    continue()  # bag files need rosbag_storage; fuzz_bag_msg covers the message decoding anyway
  endif()
  add_executable(${name} ${src})
  # Internal headers of src/io for targets that fuzz a decoder below the public file API.
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/io)
  # Only the parts a parser needs, so a half-finished part elsewhere does not block fuzzing.
  if(name STREQUAL "fuzz_run_config")
    target_link_libraries(${name} PRIVATE wearmap_mapping)
  endif()
  target_link_libraries(${name} PRIVATE wearmap_io wearmap_core Threads::Threads)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/fuzz)
  add_dependencies(fuzz_all ${name})
endforeach()
