# Surfaces of revolution only: a bowl (thin wall, open), a vase (open, bulging, with a neck) and a
# bottle (closed, with a shoulder) on a table; the rotational fitter's test scene.
name: lathes
support: {size: [1.2, 0.8, 0.05], height: 0.75}
objects:
  - {name: bowl, shape: lathe, profile: [[0.0, 0.0], [0.045, 0.0], [0.07, 0.035], [0.08, 0.06]],
     thickness: 0.004, position: [-0.2, -0.05]}
  - {name: vase, shape: lathe, profile: [[0.0, 0.0], [0.035, 0.0], [0.05, 0.06], [0.045, 0.12], [0.03, 0.17], [0.032, 0.19]],
     thickness: 0.004, position: [0.0, 0.05]}
  - {name: bottle, shape: lathe, profile: [[0.0, 0.0], [0.036, 0.0], [0.036, 0.13], [0.02, 0.17], [0.014, 0.2], [0.0, 0.2]],
     position: [0.2, -0.05]}
sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.80]}
