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
  roi: [16, 36, 461, 238]
  head_joints: [0, 0, 0, -0.5585, 0, -0.3316, -0.5759, 0, 0.1396]
truth: {position: [-0.28, 0.15, -0.1225], orientation: [0.6532814824381884, -0.2705980500730985, 0.6532814824381883, 0.2705980500730986]}
