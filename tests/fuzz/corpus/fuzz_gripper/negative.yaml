name: g
max_opening_m: -0.08
max_grip_force_n: 1e400
palm_size_m: [0.1, 0.2]
finger: {thickness_m: 0.01, width_m: 0.02, length_m: 0.05, pad_length_m: 0.06}
