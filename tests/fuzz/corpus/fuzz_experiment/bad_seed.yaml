name: bad
scenes: [tabletop/box_can]
seeds: [-1, 18446744073709551616]
