# ugrasp scene; paths are relative to this file's directory
format: ugrasp.scene/1
robot: ../../robots/icub.yaml
arm: right
start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]
table: {position: [-0.45, 0, -0.165], orientation: [1, 0, 0, 0], size: [0.6, 1.2, 0.03]}
object: ../../objects/glue_stick.yaml
camera:
  calibration: calib.yaml
  images: {left: left.png, right: right.png}
  roi: [16, 49, 505, 246]
  head_joints: [0, 0, 0, -0.5585, 0, -0.2268, -0.541, 0, 0.1396]
truth: {position: [-0.3, 0.1, -0.1], orientation: [1, 0, 0, 0]}
