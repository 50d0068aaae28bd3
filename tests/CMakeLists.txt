find_package(GTest REQUIRED)
include(GoogleTest)

# The sanitizer build (S2G_SANITIZE): every test runs with these options, so a finding fails it and
# the suppression files (third-party code only, tests/sanitize/) are found whatever the cwd. The
# s2g processes that tests spawn inherit them.
set(S2G_SANITIZER_ENV)
set(S2G_ASAN_OPTIONS "detect_leaks=1:halt_on_error=1")
if(S2G_SANITIZE)
  set(supp ${CMAKE_CURRENT_SOURCE_DIR}/sanitize)
  set(S2G_SANITIZER_ENV
    "ASAN_OPTIONS=${S2G_ASAN_OPTIONS}"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=${supp}/ubsan.supp"
    "LSAN_OPTIONS=suppressions=${supp}/lsan.supp:print_suppressions=0")
  # The same for scripts run outside ctest (tests/fuzz/run.sh, `make fuzz`): `source` this file.
  list(TRANSFORM S2G_SANITIZER_ENV PREPEND "export " OUTPUT_VARIABLE exports)
  list(JOIN exports "\n" exports)
  file(WRITE ${CMAKE_BINARY_DIR}/sanitizer.env "${exports}\n")
endif()
# Per-test time limits, in seconds, and the factor the sanitizer build stretches them by: its tests
# run 5-20 times slower (README "Sanitizers and fuzzing"), so the normal limits would fail them for
# time alone.
set(S2G_TIMEOUT_SCALE 1)
if(S2G_SANITIZE)
  set(S2G_TIMEOUT_SCALE 10)
endif()
math(EXPR S2G_TEST_TIMEOUT "600 * ${S2G_TIMEOUT_SCALE}")
# s2g_sanitizer_env(TEST...): the sanitizer options on tests that add_test registers.
function(s2g_sanitizer_env)
  if(S2G_SANITIZER_ENV)
    set_tests_properties(${ARGN} PROPERTIES ENVIRONMENT "${S2G_SANITIZER_ENV}")
  endif()
endfunction()

# The absolute paths the tests read (S2G_SOURCE_DIR, S2G_SHARED_DIR, S2G_BINARY), in a generated
# header that only the tests using them include: on every test's compile line they would make each
# fresh clone recompile every test instead of reusing ccache's objects (Makefile: CCACHE_BASEDIR).
set(S2G_BINARY_PATH ${CMAKE_BINARY_DIR}/s2g)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/support/test_paths.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/test_paths.h @ONLY)

# s2g_test(NAME SOURCES... LIBS ... [ASAN_OPTIONS opt...]): one GoogleTest executable, its tests
# registered with CTest; ASAN_OPTIONS adds to the sanitizer build's options for this executable only
# (third-party findings that ASan cannot suppress by stack; each with its reason where it is used).
function(s2g_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;ASAN_OPTIONS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support
                                             ${CMAKE_BINARY_DIR}/tests/generated)
  s2g_warnings(${name})
  if(S2G_SANITIZER_ENV)
    # Discovery (at build time) and each discovered test run through `cmake -E env` with the options.
    set(env ${S2G_SANITIZER_ENV})
    if(T_ASAN_OPTIONS)
      list(JOIN T_ASAN_OPTIONS ":" extra)
      list(TRANSFORM env REPLACE "^ASAN_OPTIONS=.*" "ASAN_OPTIONS=${S2G_ASAN_OPTIONS}:${extra}")
    endif()
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_COMMAND};-E;env;${env}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${S2G_TEST_TIMEOUT})
endfunction()

foreach(module core scenes sim modeling grasp eval reports cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(S2G_FUZZ)
  add_subdirectory(fuzz)
endif()

# The Slurm test: a real single-node Slurm runs a sharded experiment (tests/slurm/slurm_test.sh);
# it skips, saying why, where Slurm cannot start.
add_test(NAME s2g_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh ${CMAKE_BINARY_DIR}/s2g)
math(EXPR timeout "400 * ${S2G_TIMEOUT_SCALE}")
set_tests_properties(s2g_slurm PROPERTIES TIMEOUT ${timeout} SKIP_RETURN_CODE 77)
s2g_sanitizer_env(s2g_slurm)
