# libFuzzer targets (clang only): the configuration and checkpoint readers and lubdyn-shear's
# option parser. scripts/fuzz builds them with address and undefined-behaviour sanitizers and
# runs each from its seed corpus in fuzz/corpus/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LUBDYN_FUZZ needs clang (libFuzzer); configure with CMAKE_CXX_COMPILER=clang++")
endif()
foreach(target fuzz_config fuzz_checkpoint fuzz_shear_options)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE lubdyn::io lubdyn_warnings)
endforeach()
target_link_libraries(fuzz_shear_options PRIVATE lubdyn_shear_options)
