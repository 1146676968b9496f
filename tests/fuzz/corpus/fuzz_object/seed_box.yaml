# The paper's small cardboard box (Fig. 8, Fig. 13): a rectangular prism.
format: ugrasp.object/1
name: box
description: >-
  Small cardboard box, 55 x 35 x 85 mm (the bundled example scene; the paper gives no size).
  Centred, edges along the axes, the 85 mm side along z (standing). The 35 mm and 55 mm
  widths fit the iCub hand's span; Fig. 14's best grasp is from the top.
shape: {type: box, size: [0.055, 0.035, 0.085]}
texture:
  color: [0.78, 0.62, 0.42]
  patches:
    # Print on the two large faces (+-y, 55 x 85 mm), plain cardboard elsewhere: most stereo
    # matches land on the front face (Sec. 5.3.1).
    - {pattern: print, direction: [0, 1, 0], angle: 45, cell: 0.004}
    - {pattern: print, direction: [0, -1, 0], angle: 45, cell: 0.004}
