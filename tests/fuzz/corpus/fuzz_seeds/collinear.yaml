format: s2g-seeds/1
operations:
  - {op: plane, id: a, seeds: [[0, 0, 0], [1, 0, 0], [2, 0, 0]]}
