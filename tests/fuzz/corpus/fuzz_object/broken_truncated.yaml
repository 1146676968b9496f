# The paper's glue stick (Fig. 8, Fig. 16): a cylinder with a checker pasted on one side.
format: ugrasp.object/1
name: glue_stick
description: >-
  Glue stick, 28 mm diameter and 100 mm tall (a common 20 g stick; the paper gives no size).
  Axis z, centred. The iCub fingers (index 65 mm long) wrap 