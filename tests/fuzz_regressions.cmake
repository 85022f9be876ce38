# ctest fuzz.regressions (registered by fuzz/CMakeLists.txt): every input that once failed a
# fuzzer of fuzz/, kept in tests/data/fuzz/<fuzzer>/, replayed through that fuzzer (which must now
# pass it), and the file it stands for given to shoal, which must refuse it as bad input: exit
# status 2 and one line "shoal: error: ...".
#   config/             config files: shoal run --config, shoal analyze --config
#   trajectory/         trajectory files: shoal analyze, shoal run --init, shoal run --restart
#   trajectory_layout/  edits of the layout fuzzer's valid file (written out by the fuzzer)
# cmake -DSHOAL=... -DFUZZERS=build/fuzz -DDATA=tests/data/fuzz -DWORK=... -P fuzz_regressions.cmake
# Slow unwinding, as scripts/ci/sanitize.sh runs the trajectory fuzzers: the leaks inside HDF5
# that sanitize/lsan.supp suppresses are matched by frames inside libhdf5, which the fast unwinder
# does not name. Cheap here: a few inputs. A malloc of gigabytes that a damaged length asks of
# HDF5 fails, as on a real machine, where HDF5 then reports an error (scripts/ci/sanitize.sh).
if(DEFINED ENV{ASAN_OPTIONS})
  set(ENV{ASAN_OPTIONS}
      "$ENV{ASAN_OPTIONS}:fast_unwind_on_malloc=0:malloc_context_size=30:allocator_may_return_null=1")
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(failures 0)
set(count 0)

function(expect_status expected what)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK} RESULT_VARIABLE status
                  OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
  string(REGEX MATCHALL "\n" lines "${err}")
  list(LENGTH lines newlines)
  set(ok TRUE)
  if(NOT status STREQUAL "${expected}")
    set(ok FALSE)
  elseif(expected EQUAL 2 AND (NOT err MATCHES "^shoal: error: " OR NOT newlines EQUAL 1))
    set(ok FALSE)
  endif()
  if(NOT ok)
    message(SEND_ERROR "${what}: exit status ${status}, not ${expected}; stderr:\n${err}")
    math(EXPR f "${failures} + 1")
    set(failures ${f} PARENT_SCOPE)
  endif()
endfunction()

function(expect_trajectory_refused name file)
  expect_status(2 "shoal analyze ${name}"
                ${SHOAL} analyze ${file} --out never.analysis.h5 --json never.json --quiet)
  expect_status(2 "shoal run --init ${name}" ${SHOAL} run --init ${file} --out never.h5 --T 0.01
                --quiet)
  configure_file(${file} ${WORK}/restart.h5 COPYONLY)  # --restart would write to it
  expect_status(2 "shoal run --restart ${name}" ${SHOAL} run --restart restart.h5 --quiet)
  set(failures ${failures} PARENT_SCOPE)
endfunction()

foreach(fuzzer config trajectory trajectory_layout)
  file(GLOB inputs ${DATA}/${fuzzer}/*)
  foreach(input IN LISTS inputs)
    get_filename_component(name ${input} NAME)
    math(EXPR count "${count} + 1")
    if(fuzzer STREQUAL "trajectory_layout")
      set(ENV{SHOAL_FUZZ_WRITE} ${WORK}/${name}.h5)
    endif()
    expect_status(0 "shoal_${fuzzer}_fuzzer ${name}" ${FUZZERS}/shoal_${fuzzer}_fuzzer ${input})
    unset(ENV{SHOAL_FUZZ_WRITE})
    if(fuzzer STREQUAL "config")
      expect_status(2 "shoal run --config ${name}" ${SHOAL} run --config ${input} --out never.h5
                    --quiet)
      expect_status(2 "shoal analyze --config ${name}" ${SHOAL} analyze never.h5 --config ${input}
                    --quiet)
    elseif(fuzzer STREQUAL "trajectory")
      expect_trajectory_refused(${name} ${input})
    else()
      expect_trajectory_refused(${name} ${WORK}/${name}.h5)
    endif()
  endforeach()
endforeach()

if(count EQUAL 0)
  message(FATAL_ERROR "no kept inputs in ${DATA}")
endif()
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} of the checks of ${count} kept inputs failed")
endif()
message(STATUS "${count} kept inputs, each refused cleanly")
