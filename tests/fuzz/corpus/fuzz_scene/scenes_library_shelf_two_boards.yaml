# Two support surfaces in one view (issue 6, step 4: "tables, shelves, several per scan"): a low
# board and a shelf half a metre above it, two objects on each, seen by a Kinect v1 from the front and
# above, so that both boards' tops and the objects under the shelf are in sight.
name: two_boards
support: {size: [0.9, 0.4, 0.03], height: 0.45}
shelves:
  - {size: [0.9, 0.35, 0.025], height: 0.95}
objects:
  - {name: low_box, shape: box, size: [0.12, 0.08, 0.16], position: [-0.18, 0.0], yaw_deg: 20}
  - {name: low_can, shape: cylinder, radius: 0.035, height: 0.12, position: [0.15, -0.03]}
  - {name: high_can, shape: cylinder, radius: 0.04, height: 0.15, position: [-0.12, 0.0], on: 1}
  - {name: high_box, shape: box, size: [0.10, 0.07, 0.18], position: [0.17, 0.02], yaw_deg: -25, on: 1}
sensor: {model: kinect_v1, position: [0.0, -1.0, 1.55], look_at: [0.0, 0.0, 0.75]}
