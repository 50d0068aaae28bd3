name: small
scenes: [tabletop/box_can]
sensors: [kinect_v1]
seeds: [1, 2]
noise: [0, 1, 2]
methods: [autonomous, supervised]
views: first
grasps_per_object: 1
grippers: [panda, robotiq_2f85]
grasp: {friction: 0.5, placement_noise_m: 0.002}
metric_samples: 1000
sensor_page_scene: tabletop/box_can
