format: s2g-seeds/1
operations:
  - {op: plane, id: floor, seeds: [[1.0, 0.6, 0], [2.0, 0.8, 0], [1.2, 2.0, 0]], support: true}
  - {op: plane, id: wall, seed: [0, 1.8, 1.0]}
  - {op: plane, id: side, seed: [1.8, 0, 1.0]}
  - {op: cylinder, id: pipe, seeds: [[0.52, 0.42, 0.3], [0.52, 0.42, 1.2], [0.44, 0.45, 0.75], [0.55, 0.34, 0.75]]}
  - {op: cylinder, id: drum, seed: [1, 1, 0.3]}
  - {op: random_surface, id: pit, normal: [0, 0, 1], region: {min: [-1, -0.8, -0.1], max: [1, 0.8, 0.05]}}
  - {op: random_surface, id: pit2, plane: floor, region: {min: [-1, -0.8, -0.1], max: [1, 0.8, 0.05]}}
  - {op: intersect, id: edge, planes: [floor, wall]}
  - {op: corner, id: room, planes: [floor, wall, side]}
  - {op: cylinder_on_plane, id: stand, cylinder: pipe, plane: floor}
  - {op: box_from_planes, id: crate, planes: [floor, wall, side]}
