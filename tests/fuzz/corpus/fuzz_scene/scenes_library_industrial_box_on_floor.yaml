# Figure 1 of the supervised-modeling paper (../shared/papers/supervised-world-modeling-with-primitives.md,
# section 3.1, "Three overlaid scans of a box resting on the floor"), here from two Sandia structured-light
# views: a box on a floor, its +x and +y sides and its top in view, the floor reaching well past both
# ends of each visible side, so that a side plane's segmentation band collects the "wing points" of the
# floor along the side's bottom edge.
name: box_on_floor
support: {size: [4.0, 4.0, 0.05], height: 0.0}   # the floor (label 1); its upper face is z = 0
objects:
  - {name: box, shape: box, size: [0.6, 0.4, 0.5], position: [0.0, 0.0]}
sensor:
  model: sandia_sl
  position: [1.7, 0.85, 1.3]
  look_at: [0.0, 0.0, 0.2]
  views:
    - {position: [1.7, 0.85, 1.3], look_at: [0.0, 0.0, 0.2]}
    - {position: [0.85, 1.7, 1.3], look_at: [0.0, 0.0, 0.2]}
