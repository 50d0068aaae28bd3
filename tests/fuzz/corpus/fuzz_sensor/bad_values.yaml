name: k
kind: scanning_laser
min_range_m: -1
max_range_m: 1e308
