format: ugrasp.object/1
name: bad
shape: {type: cylinder, radius: 0.01, height: 0.1}
texture:
  patches:
    - {pattern: checker, direction: [0, 0, 0], angle: 200, cell: -1}
