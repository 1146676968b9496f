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
    # Black and white print on the two large faces (+-y, 55 x 85 mm; cell 6 mm, so the strokes
    # stay above 1.5 px on the front face of box_front, seen at ~63 deg to the line of sight),
    # and most stereo matches land on the face that is seen (Sec. 5.3.1). A real carton is
    # printed all over: a brown print on the narrow ends (+-x, 35 x 85 mm) and a sparser,
    # low-contrast one on the top and bottom (+-z), so the box still gives features when its
    # large faces are edge-on (box_placement_7, _8).
    - {pattern: print, direction: [0, 1, 0], angle: 45, cell: 0.006}
    - {pattern: print, direction: [0, -1, 0], angle: 45, cell: 0.006}
    - {pattern: print, direction: [1, 0, 0], angle: 45, cell: 0.005,
       colors: [[0.30, 0.20, 0.12], [0.95, 0.92, 0.85]]}
    - {pattern: print, direction: [-1, 0, 0], angle: 45, cell: 0.005,
       colors: [[0.30, 0.20, 0.12], [0.95, 0.92, 0.85]]}
    - {pattern: print, direction: [0, 0, 1], angle: 45, cell: 0.008,
       colors: [[0.55, 0.42, 0.28], [0.88, 0.76, 0.58]]}
    - {pattern: print, direction: [0, 0, -1], angle: 45, cell: 0.008,
       colors: [[0.55, 0.42, 0.28], [0.88, 0.76, 0.58]]}
