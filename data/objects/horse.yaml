# The paper's Lego horse (Fig. 3, Fig. 8): "a mesh with 152 triangles".
format: ugrasp.object/1
name: horse
description: >-
  Low-poly toy horse authored for ugrasp (generate_horse.py writes horse.obj): 152 triangles,
  closed, 69.7 mm long (x, nose forward), 20 mm thick (y), 50.8 mm tall (z, hooves at
  z = -25.4 mm), origin at the bounding-box centre. The 20 mm body and 14 mm neck fit between
  the iCub thumb and fingers.
shape: {type: mesh, file: horse.obj, scale: 1.0}
texture:
  color: [0.55, 0.35, 0.20]
  patches:
    # "a textured Lego horse" (Fig. 8): features everywhere.
    - {pattern: noise, direction: [0, 0, 1], angle: 180, cell: 0.003}
