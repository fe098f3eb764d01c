# The seed robot, physically rigid variant: the 6-joint arm of the course assignment
# "Dynamics of non-linear robotic systems", Assignment 4, with link 5's centre of mass offset
# (b5x, b5y) = (0.1, 0.1) m fixed in link 5's own frame, so that it turns with q1 + q2 + q4 + q5
# as on a real rigid link. The document added that offset in base axes, where it drops out of
# M, C and g (see seed_robot.yaml); here it does not, and M, g and tau change accordingly.
# Every other value, and the key mapping, is as in seed_robot.yaml. Units: m, rad, kg, kg m^2.
/**:  # the node that is given this file, under any name and namespace (-r __ns:=/left_arm)
  ros__parameters:
    joints: [joint1, joint2, joint3, joint4, joint5, joint6]
    gravity: [0.0, -9.81, 0.0]
    # Every revolute axis is along base z, so only Izz of each link acts (checked on load):
    # the Izz-only inertias below are intended, not a mistake; without this key the tools
    # and the node warn that no rigid body has them.
    planar_inertias: true
    joint1:
      type: revolute
      origin_xyz: [0.0, 0.0, 0.0]
      axis: [0.0, 0.0, 1.0]
      mass: 3.0
      com: [0.0, 0.0, 0.35]           # b1
      inertia: {izz: 0.01}            # Izz1
    joint2:
      type: revolute
      origin_xyz: [0.1, 0.0, 0.6]     # a1, 0, d1
      axis: [0.0, 0.0, 1.0]
      mass: 2.0
      com: [0.2, 0.0, 0.0]            # b2
      inertia: {izz: 0.015}           # Izz2
    joint3:
      type: prismatic                 # q3 moves the wrist down: axis -z
      origin_xyz: [0.4, 0.0, 0.0]     # a2
      axis: [0.0, 0.0, -1.0]
      mass: 1.5
      com: [0.0, 0.0, 0.0]
      inertia: {izz: 0.001}           # Izz3
    joint4:
      type: revolute
      origin_xyz: [0.0, 0.0, 0.0]
      axis: [0.0, 0.0, 1.0]
      mass: 1.0
      com: [0.0, 0.0, -0.1]           # -b4z
      inertia: {izz: 0.0015}          # Izz4
    joint5:
      type: revolute
      origin_xyz: [0.0, 0.0, -0.1]    # -b4z
      axis: [0.0, 0.0, 1.0]
      mass: 0.9
      com: [0.1, 0.1, -0.1]           # b5x, b5y, -b5z in link 5's own frame
      inertia: {izz: 0.02}            # Izz5
    joint6:
      type: revolute
      origin_xyz: [0.0, 0.0, -0.1]    # -b5z
      axis: [0.0, 0.0, 1.0]
      mass: 0.8
      com: [0.0, 0.0, -0.1]           # -b6z
      inertia: {izz: 0.002}           # Izz6
