name: k
kind: structured_light
widht: 640
