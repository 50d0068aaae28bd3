# Franka Emika Panda hand, as boxes (approximate; the real fingers are not boxes). Sources:
# - Franka datasheet: stroke 80 mm (40 mm per finger), continuous grip force 70 N.
# - franka_description (panda_hand URDF): finger joints 0.0584 m below the hand flange, the TCP
#   0.1034 m below it, so the pad centre lies ~0.045 m beyond the palm; fingers ~0.02 m wide.
# - Hand body ~0.20 m across the closing direction, ~0.06 m deep and 0.0584 m tall.
name: panda
max_opening_m: 0.08
max_grip_force_n: 70
palm_size_m: [0.20, 0.06, 0.0584]
finger:
  thickness_m: 0.012
  width_m: 0.02
  length_m: 0.055       # palm face to finger tip: 0.045 to the pad centre + half the pad
  pad_length_m: 0.02
  mass_kg: 0.05
