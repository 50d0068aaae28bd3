# Robotiq 2F-85 adaptive gripper in its parallel (pinch) mode, as boxes (approximate: the real
# fingers ride a four-bar linkage, so the pads also move along the approach as they close; that is
# not modelled). Sources: Robotiq 2F-85 datasheet: stroke 85 mm, grip force 20-235 N, pads ~22 mm
# wide; the body is ~0.149 m across the open fingers and ~0.075 m deep, the pad centres ~0.06 m
# beyond the coupling face of the finger base.
name: robotiq_2f85
max_opening_m: 0.085
max_grip_force_n: 235
palm_size_m: [0.149, 0.075, 0.09]
finger:
  thickness_m: 0.009
  width_m: 0.022
  length_m: 0.075       # palm face to finger tip: 0.06 to the pad centre + half the pad
  pad_length_m: 0.03
  mass_kg: 0.06
