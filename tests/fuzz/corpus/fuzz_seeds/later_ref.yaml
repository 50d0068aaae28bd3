format: s2g-seeds/1
operations:
  - {op: intersect, id: e, planes: [a, b]}
  - {op: plane, id: a, seed: [0, 0, 0]}
