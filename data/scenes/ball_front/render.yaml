# Render input: The 4 cm ball (../../objects/ball.yaml) on the table (paper §5.3.3, Fig. 18).
# `ugrasp render --scene render.yaml -o .` (../render_all.sh) writes left.png, right.png,
# calib.yaml and scene.yaml next to it. Frames and units: docs/scenes.md.
format: ugrasp.scene/1
robot: ../../robots/icub.yaml
arm: right
start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]
table: {position: [-0.45, 0.0, -0.165], orientation: [1, 0, 0, 0], size: [0.6, 1.2, 0.03]}
object: ../../objects/ball.yaml
# Head joints (rad): torso pitch, roll, yaw, neck pitch, roll, yaw, eyes tilt, version,
# vergence; chosen so the object centre projects near both image centres.
camera: {head_joints: [0, 0, 0, -0.5235, 0, -0.2268, -0.6108, 0, 0.1396]}
truth: {position: [-0.3, 0.1, -0.13], orientation: [1, 0, 0, 0]}
