# Box, can, a mug-like lathe (thin wall, closed bottom) and a bowl on a table.
name: mixed
support: {size: [1.2, 0.8, 0.05], height: 0.75}
objects:
  - {name: box, shape: box, size: [0.15, 0.06, 0.11], position: [-0.22, 0.08], yaw_deg: -20}
  - {name: can, shape: cylinder, radius: 0.035, height: 0.13, position: [-0.02, -0.10]}
  - {name: mug, shape: lathe, profile: [[0.0, 0.0], [0.04, 0.0], [0.042, 0.05], [0.043, 0.10]],
     thickness: 0.004, position: [0.14, 0.06]}
  - {name: bowl, shape: lathe, profile: [[0.0, 0.0], [0.045, 0.0], [0.07, 0.035], [0.08, 0.06]],
     thickness: 0.004, position: [0.28, -0.12]}
sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.02, 0.0, 0.80]}
