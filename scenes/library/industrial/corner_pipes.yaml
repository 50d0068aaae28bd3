# The corner of a room: floor and two walls with two vertical pipes, as in the first example of the
# supervised-modeling paper. No table: the floor, the walls and the pipes are placed freely.
name: corner_pipes
objects:
  - {name: floor, shape: box, size: [3.0, 3.0, 0.05], pose: {position: [1.5, 1.5, -0.025]}}
  - {name: wall_x, shape: box, size: [0.1, 3.0, 2.2], pose: {position: [-0.05, 1.5, 1.1]}}
  - {name: wall_y, shape: box, size: [3.0, 0.1, 2.2], pose: {position: [1.5, -0.05, 1.1]}}
  - {name: pipe_a, shape: cylinder, radius: 0.1, height: 1.5, pose: {position: [0.45, 0.35, 0.0]}}
  - {name: pipe_b, shape: cylinder, radius: 0.06, height: 1.8, pose: {position: [0.30, 1.10, 0.0]}}
sensor: {model: kinect_v1, position: [2.3, 2.1, 1.5], look_at: [0.4, 0.6, 0.7]}
