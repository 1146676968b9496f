# The paper's ball (Fig. 8, Fig. 9: "a small rubber ball (4cm diameter)").
format: ugrasp.object/1
name: ball
description: >-
  4 cm rubber ball. The only size the paper states. It fits between the iCub thumb and index
  fingertips (the hand grasps it with two fingers in Fig. 9).
shape: {type: sphere, radius: 0.02}
texture:
  color: [0.85, 0.15, 0.10]
  patches:
    # A few printed marks all round: stereo finds only a handful of points (9 in Fig. 18).
    - {pattern: print, direction: [0, 0, 1], angle: 180, cell: 0.006,
       colors: [[0.95, 0.95, 0.90], [0.10, 0.10, 0.10]]}
