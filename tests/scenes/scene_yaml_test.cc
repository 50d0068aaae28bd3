// SceneSpecToYaml: every built-in scene (all shapes, shelves, tubes, terrains, materials,
// multi-view sensors) written out and read back compiles to the same meshes, names, materials and
// sensor.
#include <gtest/gtest.h>

#include "s2g/scenes/scene.h"

namespace s2g::scenes {
namespace {

TEST(scenes_SceneYaml, BuiltinScenesReadBackTheSame) {
  const std::vector<std::string> names = BuiltinSceneNames();
  ASSERT_GE(names.size(), 11u);
  int free_poses = 0;
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const auto spec = LoadSceneSpec(name);
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    const std::string yaml = SceneSpecToYaml(spec.value());
    const auto back = ParseSceneSpec(yaml, spec.value().source, BuiltinSceneDir());
    ASSERT_TRUE(back.ok()) << back.status().message() << "\n" << yaml;
    EXPECT_EQ(SceneSpecToYaml(back.value()), yaml) << "a second round changes nothing";
    const auto a = CompileScene(spec.value()), b = CompileScene(back.value());
    ASSERT_TRUE(a.ok() && b.ok());
    const Scene& x = a.value();
    const Scene& y = b.value();
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.SupportMesh().vertices, y.SupportMesh().vertices);
    EXPECT_EQ(x.support_material.reflectivity, y.support_material.reflectivity);
    ASSERT_EQ(x.objects.size(), y.objects.size());
    for (std::size_t i = 0; i < x.objects.size(); ++i) {
      const SceneObject &o = x.objects[i], &p = y.objects[i];
      SCOPED_TRACE(o.name);
      free_poses += !spec.value().objects[i].on_support;
      EXPECT_EQ(o.name, p.name);
      EXPECT_EQ(o.shape, p.shape);
      ASSERT_EQ(o.mesh.faces, p.mesh.faces);
      // Exact but for free poses' rotations, which go through roll-pitch-yaw.
      EXPECT_LE((o.mesh.vertices - p.mesh.vertices).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_EQ(o.mass_kg, p.mass_kg);
      EXPECT_EQ(o.material.reflectivity, p.material.reflectivity);
      EXPECT_EQ(o.material.specular, p.material.specular);
      EXPECT_EQ(o.material.textureless, p.material.textureless);
    }
    EXPECT_EQ(x.sensor.model, y.sensor.model);
    EXPECT_EQ(x.sensor.position, y.sensor.position);
    EXPECT_EQ(x.sensor.look_at, y.sensor.look_at);
    ASSERT_EQ(x.sensor.views.size(), y.sensor.views.size());
    for (std::size_t v = 0; v < x.sensor.views.size(); ++v)
      EXPECT_EQ(x.sensor.views[v].position, y.sensor.views[v].position);
    ASSERT_EQ(x.sensor.params.size(), y.sensor.params.size());
    for (std::size_t k = 0; k < x.sensor.params.size(); ++k)
      EXPECT_EQ(x.sensor.params[k].value, y.sensor.params[k].value);
  }
  EXPECT_GT(free_poses, 3);  // the industrial scenes' walls, pipes and drums
}

}  // namespace
}  // namespace s2g::scenes
