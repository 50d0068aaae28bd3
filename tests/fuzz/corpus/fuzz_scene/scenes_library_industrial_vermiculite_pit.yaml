# Example 2 of the supervised-modeling paper (../shared/papers/supervised-world-modeling-with-primitives.md,
# section 5.2: "2 boards and a cylinder in a vermiculite pit"): two boards and a drum lying on a pit
# of rough granular fill (a seeded terrain: 1 cm RMS height, 5 cm correlation length), scanned by the
# Sandia structured-light scanner from two views. Each object is sunk into the fill so that the
# terrain's highest point beneath it reaches 1 cm (boards) or 2 cm (the drum) into it: no gap where
# it rests (tests/scenes/compile_test.cc checks it).
name: vermiculite_pit
objects:
  - {name: pit, shape: terrain, size: [2.0, 1.6], amplitude: 0.01, grain: 0.05, seed: 7, pose: {position: [0.0, 0.0, 0.0]}}
  - {name: board_a, shape: box, size: [0.6, 0.25, 0.02], pose: {position: [-0.45, 0.2, 0.0254], rpy_deg: [1.5, 0, 25]}}
  - {name: board_b, shape: box, size: [0.6, 0.25, 0.02], pose: {position: [0.35, -0.3, 0.0239], rpy_deg: [-3, -1.5, -40]}}
  - {name: drum, shape: cylinder, radius: 0.15, height: 0.6, pose: {position: [0.1, 0.5, 0.1587], rpy_deg: [90, 0, 80]}}
sensor:
  model: sandia_sl
  position: [-0.7, -1.4, 1.4]
  look_at: [0.0, 0.0, 0.0]
  views:
    - {position: [-0.7, -1.4, 1.4], look_at: [0.0, 0.0, 0.0]}
    - {position: [0.7, -1.4, 1.4], look_at: [0.0, 0.0, 0.0]}
