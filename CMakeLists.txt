cmake_minimum_required(VERSION 3.20)
project(wearmap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(WEARMAP_WITH_ROS "Read ROS1 bags with Debian's rosbag_storage" ON)
option(WEARMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(WEARMAP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(WEARMAP_BENCH_PCL "Comparison benchmark against PCL's NDT (needs libpcl-dev)" OFF)
if(WEARMAP_BENCH_PCL)  # bench/bench_pcl_ndt only; never in CI, not in scripts/install-deps.sh
  find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search filters registration)
endif()
option(WEARMAP_SANITIZE "Build with ASan + UBSan" OFF)
option(WEARMAP_NATIVE "Tune for this CPU (-march=native)" OFF)
option(WEARMAP_FUZZ "libFuzzer targets in fuzz/ (clang; instruments every library)" OFF)
if(WEARMAP_FUZZ)
  include(fuzz/flags.cmake)
endif()

if(WEARMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(WEARMAP_NATIVE)
  # The NDT kernel's target_clones are redundant then, and g++ 12 crashes on them with
  # -march=native (internal compiler error in ndt_factor.cpp). (On AVX-512 CPUs g++ 12 warns
  # -Wmaybe-uninitialized inside its own intrinsics headers, through Eigen: not this code.)
  add_compile_options(-march=native)
  add_compile_definitions(WEARMAP_NO_CLONES)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nanoflann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(PNG REQUIRED)
find_package(PROJ REQUIRED CONFIG)  # libproj-dev: EPSG codes -> the WKT LAS carries
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)

# One static library per part of the data flow (STYLE.md): core -> io/preprocess -> registration
# -> mapping -> eval/report; sim generates datasets. Each part's CMakeLists globs its sources.
include(cmake/wearmap_part.cmake)
foreach(part core io preprocess registration sim eval report mapping)
  add_subdirectory(src/${part})
endforeach()

add_library(wearmap INTERFACE)
target_link_libraries(wearmap INTERFACE
  wearmap_core wearmap_io wearmap_preprocess wearmap_registration wearmap_mapping
  wearmap_eval wearmap_report wearmap_sim)
add_library(wearmap::wearmap ALIAS wearmap)

add_subdirectory(apps/wearmap)

if(WEARMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WEARMAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(WEARMAP_FUZZ)
  add_subdirectory(fuzz)
endif()
