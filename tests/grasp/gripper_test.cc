#include <gtest/gtest.h>

#include "s2g/grasp/gripper.h"

namespace s2g::grasp {
namespace {

// `text` with its first `from` replaced by `to`, parsed as the gripper file `source`.
core::Result<GripperModel> ParseEdited(std::string text, const std::string& from, const std::string& to,
                                       const std::string& source) {
  text.replace(text.find(from), from.size(), to);
  return ParseGripper(text, source);
}

TEST(grasp_Gripper, BuiltInFilesLoadWithTheirDatasheetFigures) {
  EXPECT_EQ(BuiltinGripperNames(), (std::vector<std::string>{"barrett_bh8", "panda", "robotiq_2f85"}));
  const GripperModel panda = GripperModel::Panda();
  EXPECT_EQ(panda.name, "panda");
  EXPECT_DOUBLE_EQ(panda.max_opening_m, 0.08);  // Franka datasheet: 80 mm stroke
  EXPECT_DOUBLE_EQ(panda.max_grip_force_n, 70.0);
  EXPECT_DOUBLE_EQ(panda.finger_length_m - 0.5 * panda.pad_length_m, 0.045);  // pad centre beyond the palm
  const auto robotiq = LoadGripper("robotiq_2f85");
  ASSERT_TRUE(robotiq.ok()) << robotiq.status().message();
  EXPECT_DOUBLE_EQ(robotiq.value().max_opening_m, 0.085);  // 85 mm stroke
  EXPECT_TRUE(robotiq.value().Validate().ok());
}

// A bad gripper file names the file, the line and the key.
TEST(grasp_Gripper, BadFilesAreRejectedWithFileLineAndKey) {
  const std::string good =
      "name: test\n"
      "max_opening_m: 0.08\n"
      "max_grip_force_n: 70\n"
      "palm_size_m: [0.2, 0.06, 0.06]\n"
      "finger:\n"
      "  thickness_m: 0.012\n"
      "  width_m: 0.02\n"
      "  length_m: 0.055\n"
      "  pad_length_m: 0.02\n"
      "  mass_kg: 0.05\n";
  ASSERT_TRUE(ParseGripper(good, "g.yaml").ok()) << ParseGripper(good, "g.yaml").status().message();
  auto with = [&](const std::string& from, const std::string& to) { return ParseEdited(good, from, to, "g.yaml"); };
  const auto unknown = with("name: test\n", "name: test\ncolour: red\n");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("g.yaml:2: gripper: unknown key 'colour'"), std::string::npos)
      << unknown.status().message();
  const auto negative = with("  width_m: 0.02", "  width_m: -0.02");
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.status().message(), "g.yaml:7: finger.width_m: must be positive, got -0.02");
  const auto missing = with("  mass_kg: 0.05\n", "");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("missing required key 'mass_kg'"), std::string::npos);
  const auto word = with("max_opening_m: 0.08", "max_opening_m: wide");
  ASSERT_FALSE(word.ok());
  EXPECT_NE(word.status().message().find("g.yaml:2: max_opening_m: expected a number, got 'wide'"), std::string::npos)
      << word.status().message();
  // Consistent numbers, checked after parsing: the palm must span the open fingers.
  const auto narrow = with("palm_size_m: [0.2,", "palm_size_m: [0.09,");
  ASSERT_FALSE(narrow.ok());
  EXPECT_NE(narrow.status().message().find("must span the open fingers"), std::string::npos);
  EXPECT_FALSE(LoadGripper("no_such_gripper").ok());
  EXPECT_NE(LoadGripper("no_such_gripper").status().message().find("built-in: barrett_bh8, panda, robotiq_2f85"), std::string::npos);
  // A name longer than the file system takes is not there either (fuzz_experiment found it thrown).
  const auto too_long = LoadGripper(std::string(300, 'p'));
  ASSERT_FALSE(too_long.ok());
  EXPECT_NE(too_long.status().message().find("no such file nor built-in gripper"), std::string::npos)
      << too_long.status().message();
}

// A bad hand file (flexing fingers) names the line and the field too.
TEST(grasp_Gripper, BadHandFilesAreRejectedWithTheLineAndField) {
  const std::string good =
      "name: h\ntype: flexing_fingers\nmax_grip_force_n: 15\npalm_size_m: [0.12, 0.09, 0.08]\n"
      "max_spread_deg: 180\nmax_flex_deg: 140\n"
      "finger: {thickness_m: 0.02, width_m: 0.025, length_m: 0.125, pad_length_m: 0.04, mass_kg: 0.1}\n"
      "fingers:\n  - {base_m: [-0.04, 0.0], direction_deg: 0}\n  - {base_m: [0.04, 0.0], direction_deg: 180}\n";
  ASSERT_TRUE(ParseGripper(good, "h.yaml").ok()) << ParseGripper(good, "h.yaml").status().message();
  auto bad = [&](const std::string& from, const std::string& to) {
    const auto r = ParseEdited(good, from, to, "h.yaml");
    EXPECT_FALSE(r.ok()) << to;
    return r.ok() ? std::string() : r.status().message();
  };
  EXPECT_NE(bad("direction_deg: 180}", "direction_deg: 180, spread_sign: 2}").find("h.yaml:10: fingers[1].spread_sign"),
            std::string::npos);
  EXPECT_NE(bad("[0.04, 0.0]", "[0.3, 0.0]").find("outside the palm face"), std::string::npos);
  EXPECT_NE(bad("type: flexing_fingers", "type: tentacles").find("h.yaml:2: type"), std::string::npos);
  EXPECT_NE(bad("max_flex_deg: 140\n", "max_flex_deg: 140\nmax_opening_m: 0.1\n").find("max_opening_m"),
            std::string::npos);
  EXPECT_NE(bad("  - {base_m: [0.04, 0.0], direction_deg: 180}\n", "").find("at least 2 fingers"), std::string::npos);
}

}  // namespace
}  // namespace s2g::grasp
