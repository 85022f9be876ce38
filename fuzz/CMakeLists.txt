# libFuzzer targets of the readers (clang's libFuzzer, with ASan and UBSan: the sanitize preset).
# Run one: build-sanitize/fuzz/shoal_config_fuzzer -max_total_time=60 CORPUS_DIR SEED_DIR
# (.ci/run does, for each). The readers' own sources carry the coverage counters (src/).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHOAL_ENABLE_FUZZERS needs clang (libFuzzer): use the sanitize preset")
endif()

add_library(shoal_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(shoal_fuzz_support PUBLIC shoal_io)
target_include_directories(shoal_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/include)

foreach(fuzzer config trajectory trajectory_layout)
  add_executable(shoal_${fuzzer}_fuzzer ${fuzzer}_fuzzer.cpp)
  target_compile_options(shoal_${fuzzer}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(shoal_${fuzzer}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(shoal_${fuzzer}_fuzzer PRIVATE shoal_fuzz_support)
endforeach()
target_link_libraries(shoal_config_fuzzer PRIVATE shoal_config)
target_link_libraries(shoal_trajectory_layout_fuzzer PRIVATE HDF5::HDF5)

# The trajectory fuzzers' seed: a small valid file, made by the build (seeds/trajectory/).
add_executable(shoal_fuzz_seeds make_seeds.cpp)
target_link_libraries(shoal_fuzz_seeds PRIVATE shoal_fuzz_support)
add_custom_command(TARGET shoal_fuzz_seeds POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/seeds/trajectory
  COMMAND shoal_fuzz_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds/trajectory/valid.h5
  VERBATIM)

# The inputs that once failed a fuzzer, kept in tests/data/fuzz/<fuzzer>/: each replayed through
# its fuzzer, and the file it stands for refused by shoal with status 2 and one line.
add_test(NAME fuzz.regressions
         COMMAND ${CMAKE_COMMAND} -DSHOAL=$<TARGET_FILE:shoal> -DFUZZERS=${CMAKE_CURRENT_BINARY_DIR}
                 -DDATA=${PROJECT_SOURCE_DIR}/tests/data/fuzz
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/regressions
                 -P ${PROJECT_SOURCE_DIR}/tests/fuzz_regressions.cmake)
set_tests_properties(fuzz.regressions PROPERTIES
                     ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=1" LABELS cli TIMEOUT 600)
