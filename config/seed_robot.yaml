# The seed robot: the 6-joint arm of the course assignment "Dynamics of non-linear robotic
# systems", Assignment 4 (RRP + three R joints, every axis parallel to the base z axis).
# The default configuration of the inverse_dynamics node. Units: m, rad, kg, kg m^2, m/s^2.
#
# Document symbols -> keys:
#   d1 = 0.6, a1 = 0.1 -> joint2.origin_xyz [a1, 0, d1]     a2 = 0.4 -> joint3.origin_xyz [a2, 0, 0]
#   b1 = 0.35 -> joint1.com [0, 0, b1]                      b2 = 0.2 -> joint2.com [b2, 0, 0]
#   b4z = 0.1 -> joint4.com [0, 0, -b4z], joint5.origin_xyz [0, 0, -b4z]
#   b5z = 0.1 -> joint5.com [0, 0, -b5z], joint6.origin_xyz [0, 0, -b5z]
#   b6z = 0.1 -> joint6.com [0, 0, -b6z]
#   m1..m6 = 3, 2, 1.5, 1, 0.9, 0.8 -> jointN.mass;  Izz1..Izz6 -> jointN.inertia.izz
#
# b5x = b5y = 0.1 are NOT in joint5.com: the document adds link 5's (b5x, b5y) offset in *base*
# axes as a constant, and a constant offset changes neither the CoM velocity nor (beyond a
# constant) the potential energy, so it drops out of M, C and g. The document's printed numbers
# are therefore those of a chain with link 5's CoM on the joint axis, which is what this file
# describes. seed_robot_rigid.yaml has the physically rigid link (offset turning with the link).
#
# Gravity [0, -9.81, 0] is as printed in the document: the arm effectively lies on its side, so
# the prismatic joint3 carries no weight. Only Izz is given per link; that is exact here (every
# angular velocity is along z) but is not a physical rigid body: planar_inertias says so.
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
      com: [0.0, 0.0, -0.1]           # -b5z (b5x, b5y drop out: see the header)
      inertia: {izz: 0.02}            # Izz5
    joint6:
      type: revolute
      origin_xyz: [0.0, 0.0, -0.1]    # -b5z
      axis: [0.0, 0.0, 1.0]
      mass: 0.8
      com: [0.0, 0.0, -0.1]           # -b6z
      inertia: {izz: 0.002}           # Izz6
