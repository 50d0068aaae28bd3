# libFuzzer targets (S2G_FUZZ, clang; README "Sanitizers and fuzzing"): each feeds any bytes to one
# of our loaders. `make fuzz` runs them (tests/fuzz/run.sh); here each also replays its committed
# corpus (tests/fuzz/corpus/<target>/, every file once) as a test of the suite.
# s2g_fuzz(TARGET SOURCE LIBS...)
function(s2g_fuzz target source)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${ARGN})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  s2g_warnings(${target})
  # -runs=0: run every corpus file once, then stop.
  add_test(NAME ${target}_corpus
    COMMAND ${target} -runs=0 -rss_limit_mb=2048 -timeout=10 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  s2g_sanitizer_env(${target}_corpus)
endfunction()

s2g_fuzz(fuzz_pcd fuzz_pcd.cc s2g::core)
foreach(format ply obj stl)
  s2g_fuzz(fuzz_${format} fuzz_mesh.cc s2g::core)
  target_compile_definitions(fuzz_${format} PRIVATE S2G_FUZZ_MESH_EXT=".${format}")
endforeach()
s2g_fuzz(fuzz_scene fuzz_scene.cc s2g::scenes)
s2g_fuzz(fuzz_sensor fuzz_sensor.cc s2g::sim)
s2g_fuzz(fuzz_seeds fuzz_seeds.cc s2g::modeling)
s2g_fuzz(fuzz_gripper fuzz_gripper.cc s2g::grasp)
s2g_fuzz(fuzz_experiment fuzz_experiment.cc s2g::eval)
