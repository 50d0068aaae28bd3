# A box and a can on a table, seen by a Kinect v1 from the front (the first scene of the loop).
name: box_can
support: {size: [1.2, 0.8, 0.05], height: 0.75}
objects:
  - {name: can, shape: cylinder, radius: 0.033, height: 0.12, position: [0.08, -0.05]}
  - {name: box, shape: box, size: [0.16, 0.065, 0.14], position: [-0.12, 0.05], yaw_deg: 30}
sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.80]}
