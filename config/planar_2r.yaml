# A planar two-link arm (two revolute joints about z, moving in the x-y plane, gravity along -y):
# the textbook example with a closed form (Spong, Hutchinson, Vidyasagar 2006, sec. 7.4.1).
# Units: m, rad, kg, kg m^2, m/s^2. Each link is a uniform rod along its x axis.
#   l1 = 1.0 (link 1 length: joint2.origin_xyz), lc1 = 0.5, lc2 = 0.4 (CoM distances: com),
#   m1 = 2.0, m2 = 1.5, I1 = m1 l1^2 / 12, I2 = m2 l2^2 / 12 with l2 = 0.8 (inertia.izz, iyy).
# Closed form, with h = -m2 l1 lc2 sin(q2):
#   M = [[m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I1 + I2, m2 (lc2^2 + l1 lc2 cos q2) + I2],
#        [m2 (lc2^2 + l1 lc2 cos q2) + I2,                          m2 lc2^2 + I2]]
#   C = [[h qd2, h (qd1 + qd2)], [-h qd1, 0]]
#   g = [(m1 lc1 + m2 l1) 9.81 cos q1 + m2 lc2 9.81 cos(q1 + q2), m2 lc2 9.81 cos(q1 + q2)]
/**:  # the node that is given this file, under any name and namespace (-r __ns:=/left_arm)
  ros__parameters:
    joints: [shoulder, elbow]
    gravity: [0.0, -9.81, 0.0]
    shoulder:
      type: revolute
      axis: [0.0, 0.0, 1.0]
      mass: 2.0
      com: [0.5, 0.0, 0.0]
      inertia: {ixx: 0.0001, iyy: 0.16666666666666666, izz: 0.16666666666666666}
      effort_limit: 60.0
    elbow:
      type: revolute
      origin_xyz: [1.0, 0.0, 0.0]
      axis: [0.0, 0.0, 1.0]
      mass: 1.5
      com: [0.4, 0.0, 0.0]
      inertia: {ixx: 0.0001, iyy: 0.08, izz: 0.08}
      effort_limit: 30.0
