# A mesh object: tetra.obj is the fuzz target's own tetrahedron (tests/fuzz/fuzz_object.cpp).
format: ugrasp.object/1
name: tetra
description: >-
  A 50 mm tetrahedron, printed all over.
shape: {type: mesh, file: tetra.obj, scale: 1.0}
texture:
  color: [0.55, 0.35, 0.20]
  patches:
    - {pattern: noise, direction: [0, 0, 1], angle: 180, cell: 0.003}
    - {pattern: stripes, direction: [1, 0, 0], angle: 45, cell: 0.004, colors: [[0, 0, 0], [1, 1, 1]]}
