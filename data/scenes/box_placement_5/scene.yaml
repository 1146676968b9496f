# ugrasp scene; paths are relative to this file's directory
format: ugrasp.scene/1
robot: ../../robots/icub.yaml
arm: right
start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]
table: {position: [-0.45, 0, -0.165], orientation: [1, 0, 0, 0], size: [0.6, 1.2, 0.03]}
object: ../../objects/box.yaml
camera:
  calibration: calib.yaml
  images: {left: left.png, right: right.png}
  roi: [16, 32, 489, 249]
  head_joints: [0, 0, 0, -0.5934, 0, -0.2617, -0.541, 0, 0.1396]
truth: {position: [-0.3, 0.12, -0.1325], orientation: [0.696364240320019, 0.6963642403200189, 0.1227878039689728, 0.1227878039689728]}
