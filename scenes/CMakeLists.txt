s2g_module(scenes
  SOURCES src/scene.cc src/scene_yaml.cc src/generate.cc src/settle.cc src/terrain.cc src/structure.cc
  PUBLIC_DEPS s2g::core
  PRIVATE_DEPS yaml-cpp)
s2g_link_bullet(s2g_scenes)  # settling (settle.cc)
# Absolute paths, on the sources that read them only (sim/CMakeLists.txt: ccache across clones).
set_source_files_properties(src/scene.cc src/settle.cc PROPERTIES COMPILE_DEFINITIONS
  "S2G_SCENE_LIBRARY=\"${CMAKE_CURRENT_SOURCE_DIR}/library\";S2G_MESH_DIR=\"${S2G_SHARED_DIR}/data/ycb\"")
