# The CLI: one file per subcommand (cmd_*.cpp), each registers itself with the command table.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(wearmap_cli ${app_srcs})
set_target_properties(wearmap_cli PROPERTIES OUTPUT_NAME wearmap RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(wearmap_cli PRIVATE wearmap::wearmap CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
