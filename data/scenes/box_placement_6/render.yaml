# Render input: Box placement 6 of 8 (paper §5.4, Fig. 19): the box (../../objects/box.yaml) lying on a plain 35 x 85 mm face,
# turned 45 degrees about the vertical, at (-0.28, 0.15) on the table, in reach of the right arm.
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
camera: {head_joints: [0, 0, 0, -0.5585, 0, -0.3316, -0.5759, 0, 0.1396]}
truth: {position: [-0.28, 0.15, -0.1225], orientation: [0.6532814824381884, -0.2705980500730985, 0.6532814824381883, 0.2705980500730986]}
