# A teapot and a mug with a handle: surfaces of revolution with parts that no primitive explains
# (the single-view modeling paper's Fig. 4 and 8 scan teapots). The lathe bodies are the primitives;
# the handles and the spout (`tubes`, in each object's x-z plane of symmetry) are what the modeller
# must triangulate beside them and complete by mirroring.
name: teapot
support: {size: [1.2, 0.8, 0.05], height: 0.75}
objects:
  - name: teapot
    shape: lathe
    profile: [[0.0, 0.0], [0.045, 0.0], [0.068, 0.02], [0.075, 0.045], [0.068, 0.075], [0.05, 0.095],
              [0.04, 0.105], [0.03, 0.112], [0.012, 0.122], [0.008, 0.13], [0.0, 0.132]]
    tubes:
      - {path: [[-0.050, 0.090], [-0.075, 0.093], [-0.092, 0.086], [-0.102, 0.071], [-0.105, 0.055],
                [-0.102, 0.040], [-0.092, 0.028], [-0.075, 0.021], [-0.062, 0.020]], radius: 0.007}
      - {path: [[0.060, 0.030], [0.085, 0.050], [0.105, 0.080], [0.118, 0.105]], radius: [0.014, 0.011, 0.008, 0.006]}
    position: [-0.08, 0.02]
  - name: mug
    shape: lathe
    profile: [[0.0, 0.0], [0.04, 0.0], [0.042, 0.05], [0.043, 0.10]]
    thickness: 0.004
    tubes:
      - {path: [[-0.038, 0.085], [-0.058, 0.085], [-0.068, 0.075], [-0.070, 0.050], [-0.064, 0.028], [-0.040, 0.022]],
         radius: 0.006}
    position: [0.17, -0.04]
    yaw_deg: 20
sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.02, 0.0, 0.80]}
