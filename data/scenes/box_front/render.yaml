# Render input of the box seen from the front (paper §5.3.1, Fig. 13): the small box
# (../../objects/box.yaml) standing on the table 0.30 m in front of the waist and 0.10 m to the
# right, turned 90 degrees about z so that a printed 55 x 85 mm face looks at the robot.
# `ugrasp render --scene render.yaml -o .` (render_all.sh) writes left.png, right.png, calib.yaml
# and scene.yaml next to it. Frames and units: docs/scenes.md.
format: ugrasp.scene/1
robot: ../../robots/icub.yaml
arm: right
start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]
table: {position: [-0.45, 0.0, -0.165], orientation: [1, 0, 0, 0], size: [0.6, 1.2, 0.03]}
object: ../../objects/box.yaml
# Head joints (rad): torso pitch, roll, yaw, neck pitch, roll, yaw, eyes tilt, version,
# vergence; chosen so the box centre projects near both image centres.
camera: {head_joints: [0, 0, 0, -0.4887, 0, -0.2269, -0.61, 0, 0.1396]}
truth: {position: [-0.30, 0.10, -0.1075], orientation: [0.7071067811865476, 0, 0, 0.7071067811865476]}
