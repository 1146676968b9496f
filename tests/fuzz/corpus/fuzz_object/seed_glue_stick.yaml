# The paper's glue stick (Fig. 8, Fig. 16): a cylinder with a checker pasted on one side.
format: ugrasp.object/1
name: glue_stick
description: >-
  Glue stick, 28 mm diameter and 100 mm tall (a common 20 g stick; the paper gives no size).
  Axis z, centred. The iCub fingers (index 65 mm long) wrap round its 28 mm; standing on the
  table it can be grasped from the side, as in Fig. 17.
shape: {type: cylinder, radius: 0.014, height: 0.1}
texture:
  color: [0.95, 0.85, 0.20]
  patches:
    # "a patterned sheet was pasted on a side of the object (a checker)" (Sec. 5.3.2): the
    # side around +x, +-60 degrees of azimuth.
    - {pattern: checker, direction: [1, 0, 0], angle: 60, cell: 0.005,
       colors: [[0, 0, 0], [1, 1, 1]]}
