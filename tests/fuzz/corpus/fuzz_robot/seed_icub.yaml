# iCub kinematic model for ugrasp (format ugrasp.robot/1, described in docs/robot.md).
#
# Every number comes from docs/design.md "iCub facts", which cites its sources:
#   DH tables, H0, link limits    icub-main src/libraries/iKin/src/iKinFwd.cpp (iCubArm, iCubEye,
#                                 iCubFinger::allocate) @ 24c1a003
#   extra arm constraints         icub-main src/libraries/iKin/src/iKinIpOpt.cpp
#                                 (iCubAdditionalArmConstraints)
#   hand motor limits             robots-configuration iCubGenova01 icub_right_hand.xml
#   hand postures                 icub-main app/actionsRenderingEngine/conf/hand_sequences.ini,
#                                 icub-basic-demos demoRedBall config.ini
#   camera intrinsics             icub-main app/cameraCalibration/conf/icubEyes_640x480.ini
#   collision sizes               hand: icub-models mesh bounding boxes; arm/torso: approx.
#                                 (see docs/robot.md, "Collision geometry")
#
# Chains: right_arm, left_arm (torso 3 + arm 7, tip = palm frame), right_eye, left_eye (torso 3 +
# neck 3 + eyes tilt + version + vergence, tip = camera optical frame, z forward). Default tables
# are iCub v2 (v2.0-v2.7 share them); the *_v1 chains are iCub v1.0.
# Root frame: origin on the torso-pitch axis at the waist, x backward, y right, z up.
# Lengths in m; every angle (alpha, offset, limits, bias, constraint bounds) in degrees.
format: ugrasp.robot/1
name: iCub
description: iCub humanoid (v2 default, v1 variants), torso + arms + head/eyes + hands
angle_unit: deg

definitions:
  # H0 for every chain of an iCub with hardware version < 3 (root -> DH frame 0).
  root_to_dh0: &root_to_dh0
    rotation: [[0, -1, 0], [0, 0, -1], [1, 0, 0]]
    translation: [0, 0, 0]
  arm_joints: &arm_joints
    - {name: torso_pitch, min: -22.0, max: 84.0}
    - {name: torso_roll, min: -39.0, max: 39.0}
    - {name: torso_yaw, min: -59.0, max: 59.0}
    - {name: shoulder_pitch, min: -95.5, max: 5.0}
    - {name: shoulder_roll, min: 0.0, max: 160.8}
    - {name: shoulder_yaw, min: -37.0, max: 100.0}
    - {name: elbow, min: 5.5, max: 106.0}
    - {name: wrist_prosup, min: -50.0, max: 50.0}
    - {name: wrist_pitch, min: -65.0, max: 10.0}
    - {name: wrist_yaw, min: -25.0, max: 25.0}
  eye_joints: &eye_joints
    - {name: torso_pitch, min: -22.0, max: 84.0}
    - {name: torso_roll, min: -39.0, max: 39.0}
    - {name: torso_yaw, min: -59.0, max: 59.0}
    - {name: neck_pitch, min: -40.0, max: 30.0}
    - {name: neck_roll, min: -70.0, max: 60.0}
    - {name: neck_yaw, min: -55.0, max: 55.0}
    - {name: eyes_tilt, min: -35.0, max: 15.0}
    # Robot-joint boxes for version/vergence are not in the sources; these are the widest the
    # eye-pan link limits [-50, 50] allow (pan = version +- vergence/2), with vergence >= 0 (no
    # divergence). The pan limits themselves are link limits below.
    - {name: eyes_version, min: -50.0, max: 50.0}
    - {name: eyes_vergence, min: 0.0, max: 100.0}
  # Torso links shared by all chains (iCubArm / iCubEye links 0, 1).
  torso_pitch_link: &torso_pitch_link {a: 0.032, d: 0.0, alpha: 90, offset: 0, joint: torso_pitch}
  torso_roll_link: &torso_roll_link {a: 0.0, d: -0.0055, alpha: 90, offset: -90, joint: torso_roll}
  # iCubAdditionalArmConstraints (hardware < 3), on joint angles; iKin applies them to both arms.
  arm_constraints: &arm_constraints
    - {name: shoulder_cable_1, coefficients: {shoulder_pitch: 1.71, shoulder_roll: -1.71},
       min: -347.00}
    - {name: shoulder_cable_2,
       coefficients: {shoulder_pitch: 1.71, shoulder_roll: -1.71, shoulder_yaw: -1.71},
       min: -366.57, max: 112.42}
    - {name: shoulder_cable_3, coefficients: {shoulder_roll: 1, shoulder_yaw: 1},
       min: -66.60, max: 213.30}
    # sh_roll - m*sh_yaw >= n, line through (yaw, roll) = (-37, 28) and (80, 23):
    # m = -5/117, n = 28 - 5*37/117 = 3091/117 deg (26.4188).
    - {name: arm_off_torso, coefficients: {shoulder_roll: 1, shoulder_yaw: 5/117}, min: 3091/117}
    - {name: max_abduction, coefficients: {shoulder_roll: 1}, max: 100.0}
    # Forearm off the upper arm: band of the line through (elbow, prosup) = (85, 90), (105, 40):
    # m_e = -2.5, n_e = 302.5: prosup - m_e*elbow <= n_e and prosup + m_e*elbow >= -n_e.
    - {name: forearm_band_upper, coefficients: {wrist_prosup: 1, elbow: 2.5}, max: 302.5}
    - {name: forearm_band_lower, coefficients: {wrist_prosup: 1, elbow: -2.5}, min: -302.5}
  hand_motors: &hand_motors    # arm joints 7..15; iCubGenova01 limits
    - {name: hand_finger, min: 0, max: 60}
    - {name: thumb_oppose, min: 10, max: 90}
    - {name: thumb_proximal, min: 0, max: 90}
    - {name: thumb_distal, min: 0, max: 170}
    - {name: index_proximal, min: 0, max: 90}
    - {name: index_distal, min: 0, max: 170}
    - {name: middle_proximal, min: 0, max: 90}
    - {name: middle_distal, min: 0, max: 170}
    - {name: pinky, min: 0, max: 250}
  hand_postures: &hand_postures    # motors 7..15 in degrees
    open: [20, 10, 10, 10, 10, 10, 10, 10, 10]            # ARE open_hand
    pregrasp: [0, 90, 10, 10, 10, 10, 10, 10, 10]         # ARE pregrasp_hand
    closed: [0, 90, 50, 50, 50, 60, 50, 70, 150]          # ARE close_hand, final waypoint
    red_ball_closed: [20, 80, 30, 20, 30, 40, 30, 40, 150]  # demoRedBall close_hand
    # The grasp simulation's end posture: pregrasp with every flexion motor at its limit, so a
    # finger that meets nothing closes completely (ARE's close_hand stops part way).
    closed_full: [0, 90, 90, 170, 90, 170, 90, 170, 250]
  # Which motors drive which finger (the links' couplings must agree; the loader checks).
  finger_motors: &finger_motors
    thumb: [thumb_oppose, thumb_proximal, thumb_distal]
    index: [hand_finger, index_proximal, index_distal]
    middle: [middle_proximal, middle_distal]
    ring: [hand_finger, pinky]
    little: [hand_finger, pinky]
  # Phalanx capsules: radius from the 12.0-13.3 x 12.8-14.0 mm cross-sections of the
  # col_Right*1..3 meshes (approx.); each spans the DH segment of its link.
  finger_radius: &finger_radius {radius: 0.0065}

chains:
  right_arm:
    description: torso + right arm, iCub v2 (iKin right_v2), tip = palm frame
    base: *root_to_dh0
    joints: *arm_joints
    links: &right_arm_v2_links
      - *torso_pitch_link
      - *torso_roll_link
      - {a: -0.0233647, d: -0.1433, alpha: 90, offset: -105, joint: torso_yaw}
      - {a: 0.0, d: -0.10774, alpha: 90, offset: -90, joint: shoulder_pitch}
      - {a: 0.0, d: 0.0, alpha: -90, offset: -90, joint: shoulder_roll}
      - {a: -0.015, d: -0.15228, alpha: -90, offset: -105, joint: shoulder_yaw}
      - {a: 0.015, d: 0.0, alpha: 90, offset: 0, joint: elbow}
      - {a: 0.0, d: -0.1413, alpha: 90, offset: -90, joint: wrist_prosup}
      - {a: 0.0, d: 0.0, alpha: 90, offset: 90, joint: wrist_pitch}
      - {a: 0.0625, d: 0.02598, alpha: 0, offset: 180, joint: wrist_yaw}
    constraints: *arm_constraints
    # approx. sizes (docs/design.md "iCub facts" has no arm meshes): see docs/robot.md "Collision geometry".
    # zero_pose coordinates are root-frame points with every joint at 0 (arm hanging down).
    collision: &right_arm_collision
      - {name: abdomen, frame: torso_roll, coordinates: zero_pose,
         capsule: {from: [0.0, 0.0, 0.02], to: [0.0, 0.0, 0.09], radius: 0.065}}
      - {name: chest, frame: torso_yaw, coordinates: zero_pose,
         capsule: {from: [0.0, -0.05, 0.14], to: [0.0, 0.05, 0.14], radius: 0.06}}
      - {name: shoulder, frame: shoulder_pitch, coordinates: zero_pose,
         capsule: {from: [-0.01082, 0.11012, 0.1753], to: [-0.01082, 0.11012, 0.1753], radius: 0.04}}
      - {name: upper_arm, frame: shoulder_yaw, link_capsule: {radius: 0.033}}
      - {name: forearm, frame: wrist_prosup, link_capsule: {radius: 0.028}}
  left_arm:
    description: torso + left arm, iCub v2 (iKin left_v2), tip = palm frame
    base: *root_to_dh0
    joints: *arm_joints
    links:
      - *torso_pitch_link
      - *torso_roll_link
      - {a: 0.0233647, d: -0.1433, alpha: -90, offset: 105, joint: torso_yaw}
      - {a: 0.0, d: 0.10774, alpha: -90, offset: 90, joint: shoulder_pitch}
      - {a: 0.0, d: 0.0, alpha: 90, offset: -90, joint: shoulder_roll}
      - {a: 0.015, d: 0.15228, alpha: -90, offset: 75, joint: shoulder_yaw}
      - {a: -0.015, d: 0.0, alpha: 90, offset: 0, joint: elbow}
      - {a: 0.0, d: 0.1413, alpha: 90, offset: -90, joint: wrist_prosup}
      - {a: 0.0, d: 0.0, alpha: 90, offset: 90, joint: wrist_pitch}
      - {a: 0.0625, d: -0.02598, alpha: 0, offset: 0, joint: wrist_yaw}
    constraints: *arm_constraints
    collision: &left_arm_collision
      - {name: abdomen, frame: torso_roll, coordinates: zero_pose,
         capsule: {from: [0.0, 0.0, 0.02], to: [0.0, 0.0, 0.09], radius: 0.065}}
      - {name: chest, frame: torso_yaw, coordinates: zero_pose,
         capsule: {from: [0.0, -0.05, 0.14], to: [0.0, 0.05, 0.14], radius: 0.06}}
      - {name: shoulder, frame: shoulder_pitch, coordinates: zero_pose,
         capsule: {from: [-0.01082, -0.11012, 0.1753], to: [-0.01082, -0.11012, 0.1753],
                   radius: 0.04}}
      - {name: upper_arm, frame: shoulder_yaw, link_capsule: {radius: 0.033}}
      - {name: forearm, frame: wrist_prosup, link_capsule: {radius: 0.028}}
  right_arm_v1:
    description: torso + right arm, iCub v1.0 (wrist_prosup d = -0.1373, wrist_yaw d = 0.016)
    base: *root_to_dh0
    joints: *arm_joints
    links:
      - *torso_pitch_link
      - *torso_roll_link
      - {a: -0.0233647, d: -0.1433, alpha: 90, offset: -105, joint: torso_yaw}
      - {a: 0.0, d: -0.10774, alpha: 90, offset: -90, joint: shoulder_pitch}
      - {a: 0.0, d: 0.0, alpha: -90, offset: -90, joint: shoulder_roll}
      - {a: -0.015, d: -0.15228, alpha: -90, offset: -105, joint: shoulder_yaw}
      - {a: 0.015, d: 0.0, alpha: 90, offset: 0, joint: elbow}
      - {a: 0.0, d: -0.1373, alpha: 90, offset: -90, joint: wrist_prosup}
      - {a: 0.0, d: 0.0, alpha: 90, offset: 90, joint: wrist_pitch}
      - {a: 0.0625, d: 0.016, alpha: 0, offset: 180, joint: wrist_yaw}
    constraints: *arm_constraints
    collision: *right_arm_collision
  left_arm_v1:
    description: torso + left arm, iCub v1.0 (wrist_prosup d = 0.1373, wrist_yaw d = -0.016)
    base: *root_to_dh0
    joints: *arm_joints
    links:
      - *torso_pitch_link
      - *torso_roll_link
      - {a: 0.0233647, d: -0.1433, alpha: -90, offset: 105, joint: torso_yaw}
      - {a: 0.0, d: 0.10774, alpha: -90, offset: 90, joint: shoulder_pitch}
      - {a: 0.0, d: 0.0, alpha: 90, offset: -90, joint: shoulder_roll}
      - {a: 0.015, d: 0.15228, alpha: -90, offset: 75, joint: shoulder_yaw}
      - {a: -0.015, d: 0.0, alpha: 90, offset: 0, joint: elbow}
      - {a: 0.0, d: 0.1373, alpha: 90, offset: -90, joint: wrist_prosup}
      - {a: 0.0, d: 0.0, alpha: 90, offset: 90, joint: wrist_pitch}
      - {a: 0.0625, d: -0.016, alpha: 0, offset: 0, joint: wrist_yaw}
    constraints: *arm_constraints
    collision: *left_arm_collision
  right_eye:
    description: torso + neck + right eye, iCub v2.0-2.7 head (HN = I), tip = camera frame
    base: *root_to_dh0
    joints: *eye_joints
    links:
      - *torso_pitch_link
      - *torso_roll_link
      - {a: 0.0, d: -0.2233, alpha: -90, offset: -90, joint: torso_yaw}
      - &neck_pitch_v2 {a: 0.0095, d: 0.0, alpha: 90, offset: 90, joint: neck_pitch}
      - &neck_roll_v2 {a: 0.0, d: 0.0, alpha: -90, offset: -90, joint: neck_roll}
      - &neck_yaw_v2 {a: -0.0509, d: 0.08205, alpha: -90, offset: 90, joint: neck_yaw}
      - &right_eye_tilt {a: 0.0, d: 0.034, alpha: -90, offset: 0, joint: eyes_tilt}
      - &right_eye_pan {name: right_eye_pan, a: 0.0, d: 0.0, alpha: 90, offset: -90,
                        coupling: {eyes_version: 1, eyes_vergence: -1/2}, min: -50, max: 50}
  left_eye:
    description: torso + neck + left eye, iCub v2.0-2.7 head (HN = I), tip = camera frame
    base: *root_to_dh0
    joints: *eye_joints
    links:
      - *torso_pitch_link
      - *torso_roll_link
      - {a: 0.0, d: -0.2233, alpha: -90, offset: -90, joint: torso_yaw}
      - *neck_pitch_v2
      - *neck_roll_v2
      - *neck_yaw_v2
      - &left_eye_tilt {a: 0.0, d: -0.034, alpha: -90, offset: 0, joint: eyes_tilt}
      - &left_eye_pan {name: left_eye_pan, a: 0.0, d: 0.0, alpha: 90, offset: -90,
                       coupling: {eyes_version: 1, eyes_vergence: 1/2}, min: -50, max: 50}
  right_eye_v1:
    description: torso + neck + right eye, iCub v1 head
    base: *root_to_dh0
    joints: *eye_joints
    links:
      - *torso_pitch_link
      - *torso_roll_link
      - {a: 0.00231, d: -0.1933, alpha: -90, offset: -90, joint: torso_yaw}
      - &neck_pitch_v1 {a: 0.033, d: 0.0, alpha: 90, offset: 90, joint: neck_pitch}
      - &neck_roll_v1 {a: 0.0, d: 0.001, alpha: -90, offset: -90, joint: neck_roll}
      - &neck_yaw_v1 {a: -0.054, d: 0.0825, alpha: -90, offset: 90, joint: neck_yaw}
      - *right_eye_tilt
      - *right_eye_pan
  left_eye_v1:
    description: torso + neck + left eye, iCub v1 head
    base: *root_to_dh0
    joints: *eye_joints
    links:
      - *torso_pitch_link
      - *torso_roll_link
      - {a: 0.00231, d: -0.1933, alpha: -90, offset: -90, joint: torso_yaw}
      - *neck_pitch_v1
      - *neck_roll_v1
      - *neck_yaw_v1
      - *left_eye_tilt
      - *left_eye_pan

hands:
  right_hand:
    description: iCub right hand (iCubFinger right_*, thumb version b), palm = right_arm tip
    arm: right_arm
    motors: *hand_motors
    postures: *hand_postures
    grasp:
      # Palm frame: fingers extend along +x and curl toward +z; the opposed thumb stands along
      # +z and curls toward +x. Centre: where thumb and finger tips meet half way from pregrasp
      # to closed_full (fingertip FK: thumb (22, 20, 24) mm, index (26, -23, 42), middle
      # (28, -8, 45)), rounded.
      approach: [0, 0, 1]
      closing: [1, 0, 0]
      centre: [0.025, 0.0, 0.03]
      open: pregrasp
      closed: closed_full
      finger_motors: *finger_motors
    palm:
      # col_RightHandPalm.dae bounding box 78.8 x 67.0 x 29.7 mm (includes the wrist part),
      # where icub-models @ dca8c618 places it (iCub_manual/robots/iCubGazeboV2_5_visuomanip/
      # model.urdf): its vertices through the r_hand collision origin and the inverse of
      # r_hand_dh_frame_fixed_joint (that frame is this palm frame: the URDF finger joints
      # land within 1.6 mm of the iKin bases) span x -72.1..6.7, y -35.0..32.0, z -26.7..3.0 mm.
      # The palm ends before the fingers' flexion axes (x = 14.5..17.8 mm), which it used to
      # cover; its surface is 3 mm above z = 0.
      - {name: palm, box: {center: [-0.0327, -0.0015, -0.01185], size: [0.0788, 0.067, 0.0297]}}
    fingers:
      thumb:
        base:
          matrix:
            - [0.478469, 0.063689, -0.875792, -0.024029759]
            - [-0.878095, 0.039246, -0.476873, -0.01193433]
            - [0.004, 0.997198, 0.074703, -0.00168926]
        links:
          - {name: oppose, a: 0.0, d: 0.0, alpha: -90, offset: 0, joint: thumb_oppose}
          - {name: metacarpal, a: 0.0210, d: 0.0056, alpha: 0, offset: 0, coupling: {},
             min: 0, max: 0}
          - {name: proximal, a: 0.0260, d: 0.0, alpha: 0, offset: 0, joint: thumb_proximal}
          - {name: medial, a: 0.0220, d: 0.0, alpha: 0, offset: 0,
             coupling: {thumb_distal: 1/2}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {thumb_distal: 1/2}, min: 0, max: 90}
        collision: &thumb_collision
          - {name: thumb_metacarpal, frame: metacarpal, link_capsule: *finger_radius}
          - {name: thumb_proximal, frame: proximal, link_capsule: *finger_radius}
          - {name: thumb_medial, frame: medial, link_capsule: *finger_radius}
          - {name: thumb_distal, frame: distal, link_capsule: *finger_radius}
      index:
        base:
          matrix:
            - [0.898138, 0.439714, 0.0, 0.00245549]
            - [-0.43804, 0.89472, 0.087156, -0.025320433]
            - [0.038324, -0.078278, 0.996195, -0.010973325]
        links:
          # (abd_max - hand_finger)/3 with abd_max = 60 (the motor's max): 20 - m0/3.
          - {name: abduction, a: 0.0148, d: 0.0, alpha: 90, offset: 0,
             coupling: {hand_finger: -1/3}, bias: 20, min: 0, max: 20}
          - {name: proximal, a: 0.0259, d: 0.0, alpha: 0, offset: 0, joint: index_proximal}
          - {name: medial, a: 0.0220, d: 0.0, alpha: 0, offset: 0,
             coupling: {index_distal: 1/2}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {index_distal: 1/2}, min: 0, max: 90}
        collision: &index_collision
          - {name: index_proximal, frame: proximal, link_capsule: *finger_radius}
          - {name: index_medial, frame: medial, link_capsule: *finger_radius}
          - {name: index_distal, frame: distal, link_capsule: *finger_radius}
      middle:
        base:
          matrix:
            - [1.0, 0.0, 0.0, 0.0178]
            - [0.0, 0.0, -1.0, -0.00830233]
            - [0.0, 1.0, 0.0, -0.0118]
        links:
          - {name: proximal, a: 0.0285, d: 0.0, alpha: 0, offset: 0, joint: middle_proximal}
          - {name: medial, a: 0.0240, d: 0.0, alpha: 0, offset: 0,
             coupling: {middle_distal: 1/2}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {middle_distal: 1/2}, min: 0, max: 90}
        collision: &middle_collision
          - {name: middle_proximal, frame: proximal, link_capsule: *finger_radius}
          - {name: middle_medial, frame: medial, link_capsule: *finger_radius}
          - {name: middle_distal, frame: distal, link_capsule: *finger_radius}
      ring:
        base:
          matrix:
            - [0.9998, 0.0192, 0.0, 0.001569230]
            - [0.0191, -0.9960, 0.0872, 0.007158757]
            - [0.0017, -0.0871, -0.9962, -0.011458935]
        links:
          - {name: abduction, a: 0.0148, d: 0.0, alpha: -90, offset: -20,
             coupling: {hand_finger: -1/3}, bias: 20, min: 0, max: 20}
          - {name: proximal, a: 0.0259, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: medial, a: 0.0220, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
        collision: &ring_collision
          - {name: ring_proximal, frame: proximal, link_capsule: *finger_radius}
          - {name: ring_medial, frame: medial, link_capsule: *finger_radius}
          - {name: ring_distal, frame: distal, link_capsule: *finger_radius}
      little:
        base:
          matrix:
            - [0.9998, 0.0192, 0.0, -0.00042147]
            - [0.0191, -0.9960, 0.0872, 0.0232755]
            - [0.0017, -0.0871, -0.9962, -0.00956329]
        links:
          - {name: abduction, a: 0.0148, d: 0.0, alpha: -90, offset: -20,
             coupling: {hand_finger: -1/3}, bias: 20, min: 0, max: 20}
          - {name: proximal, a: 0.0219, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: medial, a: 0.0190, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
        collision: &little_collision
          - {name: little_proximal, frame: proximal, link_capsule: *finger_radius}
          - {name: little_medial, frame: medial, link_capsule: *finger_radius}
          - {name: little_distal, frame: distal, link_capsule: *finger_radius}
  left_hand:
    description: >-
      iCub left hand: the right hand mirrored as iKin does it (link 0 twists and the thumb's
      metacarpal D negated; H0 entries negated as docs/design.md "iCub facts" lists), palm = left_arm tip, palm
      faces -z
    arm: left_arm
    motors: *hand_motors
    postures: *hand_postures
    grasp:
      # The right hand's, mirrored through the palm plane (the left palm faces -z).
      approach: [0, 0, -1]
      closing: [1, 0, 0]
      centre: [0.025, 0.0, -0.03]
      open: pregrasp
      closed: closed_full
      finger_motors: *finger_motors
    palm:
      # The right palm box mirrored through the palm plane, like the finger bases.
      - {name: palm, box: {center: [-0.0327, -0.0015, 0.01185], size: [0.0788, 0.067, 0.0297]}}
    fingers:
      thumb:
        base:
          # docs/design.md "iCub facts" negates (2,1), (0,2), (1,2), (2,3) of the right thumb's H0; with (2,0) = 0.004
          # left as is the matrix is 8e-3 off orthonormal, so (2,0) is negated too: the exact
          # mirror diag(1,1,-1)·H0·diag(1,1,-1), like the other fingers.
          matrix:
            - [0.478469, 0.063689, 0.875792, -0.024029759]
            - [-0.878095, 0.039246, 0.476873, -0.01193433]
            - [-0.004, -0.997198, 0.074703, 0.00168926]
        links:
          - {name: oppose, a: 0.0, d: 0.0, alpha: 90, offset: 0, joint: thumb_oppose}
          - {name: metacarpal, a: 0.0210, d: -0.0056, alpha: 0, offset: 0, coupling: {},
             min: 0, max: 0}
          - {name: proximal, a: 0.0260, d: 0.0, alpha: 0, offset: 0, joint: thumb_proximal}
          - {name: medial, a: 0.0220, d: 0.0, alpha: 0, offset: 0,
             coupling: {thumb_distal: 1/2}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {thumb_distal: 1/2}, min: 0, max: 90}
        collision: *thumb_collision
      index:
        base:
          matrix:
            - [0.898138, 0.439714, 0.0, 0.00245549]
            - [-0.43804, 0.89472, -0.087156, -0.025320433]
            - [-0.038324, 0.078278, 0.996195, 0.010973325]
        links:
          - {name: abduction, a: 0.0148, d: 0.0, alpha: -90, offset: 0,
             coupling: {hand_finger: -1/3}, bias: 20, min: 0, max: 20}
          - {name: proximal, a: 0.0259, d: 0.0, alpha: 0, offset: 0, joint: index_proximal}
          - {name: medial, a: 0.0220, d: 0.0, alpha: 0, offset: 0,
             coupling: {index_distal: 1/2}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {index_distal: 1/2}, min: 0, max: 90}
        collision: *index_collision
      middle:
        base:
          matrix:
            - [1.0, 0.0, 0.0, 0.0178]
            - [0.0, 0.0, 1.0, -0.00830233]
            - [0.0, -1.0, 0.0, 0.0118]
        links:
          - {name: proximal, a: 0.0285, d: 0.0, alpha: 0, offset: 0, joint: middle_proximal}
          - {name: medial, a: 0.0240, d: 0.0, alpha: 0, offset: 0,
             coupling: {middle_distal: 1/2}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {middle_distal: 1/2}, min: 0, max: 90}
        collision: *middle_collision
      ring:
        base:
          matrix:
            - [0.9998, 0.0192, 0.0, 0.001569230]
            - [0.0191, -0.9960, -0.0872, 0.007158757]
            - [-0.0017, 0.0871, -0.9962, 0.011458935]
        links:
          - {name: abduction, a: 0.0148, d: 0.0, alpha: 90, offset: -20,
             coupling: {hand_finger: -1/3}, bias: 20, min: 0, max: 20}
          - {name: proximal, a: 0.0259, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: medial, a: 0.0220, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
        collision: *ring_collision
      little:
        base:
          matrix:
            - [0.9998, 0.0192, 0.0, -0.00042147]
            - [0.0191, -0.9960, -0.0872, 0.0232755]
            - [-0.0017, 0.0871, -0.9962, 0.00956329]
        links:
          - {name: abduction, a: 0.0148, d: 0.0, alpha: 90, offset: -20,
             coupling: {hand_finger: -1/3}, bias: 20, min: 0, max: 20}
          - {name: proximal, a: 0.0219, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: medial, a: 0.0190, d: 0.0, alpha: 0, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
          - {name: distal, a: 0.0168, d: 0.0, alpha: -90, offset: 0,
             coupling: {pinky: 1/3}, min: 0, max: 90}
        collision: *little_collision

cameras:
  # Real-robot calibration icubEyes_640x480.ini (one robot's calibration, not a spec).
  left:
    description: left eye camera, real iCub, 640x480
    chain: left_eye
    width: 640
    height: 480
    fx: 443.59549
    fy: 444.751606
    cx: 344.89962
    cy: 207.652054
    distortion: [-0.32121817642921552, 0.081499928514089562, -0.000925993397250783,
                 2.6147302026114336e-05]
  right:
    description: right eye camera, real iCub, 640x480
    chain: right_eye
    width: 640
    height: 480
    fx: 446.30787465601099
    fy: 448.44778322512855
    cx: 313.73434091798771
    cy: 224.4691342181579
    distortion: [-0.32616218659596552, 0.086072743232755614, -0.001835706149853529,
                 -0.001007764102799745]
