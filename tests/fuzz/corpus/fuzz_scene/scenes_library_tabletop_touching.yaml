# Objects that touch side by side, which Euclidean clustering merges into two clusters: a tall box
# against a cube, and a can against a box. The modeller must cut them where their surfaces fold
# inwards (issue 6, step 4: "clusters are split where fitted primitives say two objects touch").
name: touching
support: {size: [1.2, 0.8, 0.05], height: 0.75}
objects:
  - {name: box_a, shape: box, size: [0.12, 0.08, 0.15], position: [-0.16, 0.0]}
  - {name: box_b, shape: box, size: [0.10, 0.10, 0.10], position: [-0.05, 0.0]}
  - {name: can, shape: cylinder, radius: 0.035, height: 0.13, position: [0.09, 0.0]}
  - {name: box_c, shape: box, size: [0.10, 0.06, 0.12], position: [0.175, 0.0]}
sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.80]}
