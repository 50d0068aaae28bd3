# A three-finger hand in the manner of the Barrett BH8, with simplified kinematics: each finger is
# one rigid link (the BH8 has two coupled links, ~70 mm and ~56 mm) hinged on the palm face.
# Approximate figures after Barrett Technology's BH8-series datasheets:
# - spread 0-180 deg (fingers F1 and F2 turn about their bases, in opposite senses; F3 is fixed);
# - finger flexion 0-140 deg (the proximal joint's range);
# - ~15 N active force at the fingertip; hand ~0.98 kg, a finger ~0.1 kg;
# - palm ~0.12 m x 0.09 m; F1 and F2 side by side 50 mm apart facing F3 at spread 0, 80 mm
#   across (G's origin midway).
name: barrett_bh8
type: flexing_fingers
max_grip_force_n: 15
palm_size_m: [0.12, 0.09, 0.08]
max_spread_deg: 180
max_flex_deg: 140
finger:
  thickness_m: 0.02
  width_m: 0.025
  length_m: 0.125       # the two links straight
  pad_length_m: 0.04
  mass_kg: 0.1
fingers:
  - {base_m: [-0.04, 0.0], direction_deg: 0, spread_sign: 0}      # F3, the thumb
  - {base_m: [0.04, 0.025], direction_deg: 180, spread_sign: 1}  # F1
  - {base_m: [0.04, -0.025], direction_deg: 180, spread_sign: -1}  # F2
