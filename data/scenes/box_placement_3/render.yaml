# Render input: Box placement 3 of 8 (paper §5.4, Fig. 19): the box (../../objects/box.yaml) standing (85 mm side vertical),
# turned 0 degrees about the vertical, at (-0.26, 0.18) on the table, in reach of the right arm.
# `ugrasp render --scene render.yaml -o .` (../render_all.sh) writes left.png, right.png,
# calib.yaml and scene.yaml next to it. Frames and units: docs/scenes.md.
format: ugrasp.scene/1
robot: ../../robots/icub.yaml
arm: right
start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]
table: {position: [-0.45, 0.0, -0.165], orientation: [1, 0, 0, 0], size: [0.6, 1.2, 0.03]}
object: ../../objects/box.yaml
# Head joints (rad): torso pitch, roll, yaw, neck pitch, roll, yaw, eyes tilt, version,
# vergence; chosen so the object centre projects near both image centres.
camera: {head_joints: [0, 0, 0, -0.6981, 0, -0.4014, -0.4712, 0, 0.1396]}
truth: {position: [-0.26, 0.18, -0.1075], orientation: [1, 0, 0, 0]}
