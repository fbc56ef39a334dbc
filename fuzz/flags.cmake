# Included by the top-level CMakeLists before the libraries when -DWEARMAP_FUZZ=ON: every wearmap
# library gets libFuzzer coverage + ASan + UBSan; fuzz/CMakeLists.txt links the targets with
# -fsanitize=fuzzer. clang only (Debian clang 14: CC=clang CXX=clang++).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "WEARMAP_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()
set(WEARMAP_FUZZ_SANITIZERS address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${WEARMAP_FUZZ_SANITIZERS}
                    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=${WEARMAP_FUZZ_SANITIZERS})
