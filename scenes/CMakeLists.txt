s2g_module(scenes
  SOURCES src/scene.cc src/scene_yaml.cc src/generate.cc src/settle.cc src/terrain.cc src/structure.cc
  PUBLIC_DEPS s2g::core
  PRIVATE_DEPS yaml-cpp)
s2g_link_bullet(s2g_scenes)  # settling (settle.cc)
target_compile_definitions(s2g_scenes PRIVATE S2G_SCENE_LIBRARY="${CMAKE_CURRENT_SOURCE_DIR}/library"
  S2G_MESH_DIR="${S2G_SHARED_DIR}/data/ycb")
