# Example 1 of the supervised-modeling paper (../shared/papers/supervised-world-modeling-with-primitives.md,
# section 5.1: "2 cylinders in a corner taken from 2 overlaid scans"): the corner of a room, floor and
# two walls, with two pipes standing on the floor, scanned by the Sandia structured-light scanner from
# two views (overlaid with the default registration error, sim/include/s2g/sim/multi_view.h). No
# table: the floor, the walls and the pipes are placed freely.
name: corner_pipes
objects:
  - {name: floor, shape: box, size: [3.0, 3.0, 0.05], pose: {position: [1.5, 1.5, -0.025]}}
  - {name: wall_x, shape: box, size: [0.1, 3.0, 2.2], pose: {position: [-0.05, 1.5, 1.1]}}
  - {name: wall_y, shape: box, size: [3.0, 0.1, 2.2], pose: {position: [1.5, -0.05, 1.1]}}
  - {name: pipe_a, shape: cylinder, radius: 0.1, height: 1.5, pose: {position: [0.45, 0.35, 0.0]}}
  - {name: pipe_b, shape: cylinder, radius: 0.06, height: 1.8, pose: {position: [0.30, 1.10, 0.0]}}
# position/look_at: view 0, also the pose of single-view scans (the default experiment scans with the
# Kinect from here, as before the views were added).
sensor:
  model: sandia_sl
  position: [2.3, 2.1, 1.5]
  look_at: [0.4, 0.6, 0.7]
  views:
    - {position: [2.3, 2.1, 1.5], look_at: [0.4, 0.6, 0.7]}
    - {position: [1.35, 2.75, 1.6], look_at: [0.5, 0.4, 0.7]}
