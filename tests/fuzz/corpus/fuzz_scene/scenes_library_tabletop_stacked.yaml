# Boxes stacked on boxes (the mOSD "stacked boxes" case): the smaller on top, turned against the
# lower; a can beside them. Euclidean clustering merges each stack into one cluster.
name: stacked
support: {size: [1.2, 0.8, 0.05], height: 0.75}
objects:
  - {name: base_box, shape: box, size: [0.20, 0.12, 0.10], position: [-0.08, 0.02], yaw_deg: 15}
  - {name: top_box, shape: box, size: [0.12, 0.08, 0.07], pose: {position: [-0.07, 0.03, 0.885], rpy_deg: [0, 0, 40]}}
  - {name: can, shape: cylinder, radius: 0.033, height: 0.12, position: [0.14, -0.04]}
sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.80]}
