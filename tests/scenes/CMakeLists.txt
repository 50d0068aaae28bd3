# Suites are prefixed scenes_ so that `ctest -R scenes` selects this module.
s2g_test(s2g_scenes_test
  SOURCES parse_test.cc compile_test.cc generate_test.cc settle_test.cc scene_yaml_test.cc terrain_test.cc
  LIBS s2g::scenes)
