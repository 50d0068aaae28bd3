name: lt
objects:
  - {name: t, shape: terrain, size: [0.5, 0.5], amplitude: 0.01, grain: 0.1, seed: 1, pose: {position: [0, 0, 0]}}
  - {name: l, shape: lathe, profile: [[0, 0], [0.03, 0], [0.04, 0.05], [0, 0.06]], pose: {position: [0, 0, 0.2]}}
  - {name: c, shape: cone, radius: 0.03, height: 0.05, pose: {position: [0.2, 0, 0.2], rpy_deg: [0, 90, 0]}}
sensor: {model: sr4000, position: [0, -1, 1], look_at: [0, 0, 0], integration_time_us: 1000}
