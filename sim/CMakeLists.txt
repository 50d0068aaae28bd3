# Sources by folder: a new sensor kind is one new file in src/kinds/ plus its line in src/sensor_kinds.cc.
file(GLOB S2G_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/src/kinds/*.cc)
s2g_module(sim
  SOURCES ${S2G_SIM_SOURCES}
  PUBLIC_DEPS s2g::core s2g::scenes
  PRIVATE_DEPS embree TBB::tbb nlohmann_json::nlohmann_json yaml-cpp)
# An absolute path, on the one source that reads it: on every compile line it would keep ccache from
# reusing the module's objects in another clone (Makefile: CCACHE_BASEDIR).
set_source_files_properties(src/sensor.cc PROPERTIES COMPILE_DEFINITIONS "S2G_SENSOR_LIBRARY=\"${CMAKE_CURRENT_SOURCE_DIR}/sensors\"")
# No code here reads errno or the floating-point exception flags; without them the compiler can
# vectorise the sensors' per-pixel models (sqrt, selects). IEEE results are unchanged.
target_compile_options(s2g_sim PRIVATE -fno-math-errno -fno-trapping-math)
