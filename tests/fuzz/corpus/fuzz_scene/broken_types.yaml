name: x
support: {size: [1, 0.8], height: nan}
objects:
  - {name: a, shape: box, size: 0.1, position: [0, 0]}
  - {name: a, shape: sphere, radius: -1}
