# The glue stick (data/objects/glue_stick.yaml, a cylinder r 14 mm, h 100 mm) standing on the
# table in front of the iCub, within reach of the right arm. Format: docs/scenes.md.
#
# World = the iCub root frame: origin on the torso-pitch axis at the waist, x backward, y right,
# z up (objects in front of the robot have x < 0). Metres, radians; quaternions [w, x, y, z].
format: ugrasp.scene/1
robot: ../robots/icub.yaml
arm: right                  # chains right_arm (torso 3 + arm 7) and right_hand
# torso pitch, roll, yaw; shoulder pitch, roll, yaw; elbow; wrist pro-supination, pitch, yaw
start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]
# 0.6 m deep, 1.2 m wide, 3 cm thick; its front edge 0.15 m in front of the waist, its top at
# z = -0.165 + 0.03 / 2 = -0.15.
table: {position: [-0.45, 0.0, -0.165], orientation: [1, 0, 0, 0], size: [0.6, 1.2, 0.03]}
obstacles: []
object: ../objects/glue_stick.yaml
# Standing on the table top (centre at -0.15 + 0.1 / 2), 0.30 m in front and 0.10 m to the
# right of the waist, axis vertical.
truth: {position: [-0.30, 0.10, -0.10], orientation: [1, 0, 0, 0]}
