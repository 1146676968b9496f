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
  roi: [16, 16, 406, 254]
  head_joints: [0, 0, 0, -0.5934, 0, -0.2967, -0.6108, 0, 0.1396]
truth: {position: [-0.25, 0.12, -0.1075], orientation: [0.2588190451025207, 0, 0, 0.9659258262890683]}
