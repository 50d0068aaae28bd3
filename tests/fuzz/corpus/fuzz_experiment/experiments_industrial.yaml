# The four industrial scenes of the supervised-modeling paper (scenes/library/industrial/), each
# scanned by the Sandia structured-light scanner from the scene's two views (view 1 registered with
# the default 2 mm / 0.2 degree error) and modeled by both methods on the same overlaid scan:
# `s2g run experiments/industrial.yaml -o out_industrial`.
name: industrial
scenes: [industrial/corner_pipes, industrial/box_on_floor, industrial/crate_corner, industrial/vermiculite_pit]
sensors: [sandia_sl]
seeds: [1]
methods: [autonomous, supervised]
views: scene
grasps_per_object: 1
metric_samples: 5000
sensor_page_scene: industrial/crate_corner
