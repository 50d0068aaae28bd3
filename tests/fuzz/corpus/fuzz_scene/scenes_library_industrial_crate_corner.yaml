# A box seen on three faces only (the supervised-modeling paper,
# ../shared/papers/supervised-world-modeling-with-primitives.md, section 4, boxes from three adjacent
# planes: "boxes occasionally appear as only three planes"): a crate on the floor near the corner of a
# room, its top and its +x and +y sides in view of two Sandia structured-light views from the open
# diagonal; its -x and -y sides face the walls, its bottom the floor.
name: crate_corner
support: {size: [3.0, 3.0, 0.05], height: 0.0, position: [1.5, 1.5]}   # the floor (label 1), z = 0
objects:
  - {name: wall_x, shape: box, size: [0.1, 3.0, 2.2], pose: {position: [-0.05, 1.5, 1.1]}}
  - {name: wall_y, shape: box, size: [3.0, 0.1, 2.2], pose: {position: [1.5, -0.05, 1.1]}}
  - {name: crate, shape: box, size: [0.8, 0.6, 0.5], position: [0.65, 0.55]}
sensor:
  model: sandia_sl
  position: [2.7, 1.7, 1.7]
  look_at: [0.6, 0.5, 0.3]
  views:
    - {position: [2.7, 1.7, 1.7], look_at: [0.6, 0.5, 0.3]}
    - {position: [1.7, 2.7, 1.7], look_at: [0.6, 0.5, 0.3]}
