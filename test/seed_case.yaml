# The reference case of the seed document (course assignment "Dynamics of non-linear robotic
# systems", Assignment 4) for config/seed_robot.yaml: the one place the tests, the demo and the
# benchmarks take it from. Units: rad, m, s, kg m^2, N m, N.
#
# q = [50 deg, 30 deg, 0.15 m, 90 deg, -30 deg, 10 deg]. dq1, dq2 are recovered exactly from the
# printed C; dq3..dq6 do not enter C in this model (0). The document prints no ddq; this one
# reproduces its six torques to within 2e-5 (compare the printout at +-5e-5).
position: [0.8726646259971648, 0.5235987755982988, 0.15, 1.5707963267948966,
           -0.5235987755982988, 0.17453292519943295]
velocity: [0.2, 0.3, 0.0, 0.0, 0.0, 0.0]
acceleration: [0.10, 0.15, 0.10, 0.07, 0.06, 0.12]

# What the document prints (4 decimals).
printed:
  M: [[1.2238, 0.9716, 0.0, 0.0235, 0.0220, 0.0020],
      [0.9716, 0.7915, 0.0, 0.0235, 0.0220, 0.0020],
      [0.0, 0.0, 4.2000, 0.0, 0.0, 0.0],
      [0.0235, 0.0235, 0.0, 0.0235, 0.0220, 0.0020],
      [0.0220, 0.0220, 0.0, 0.0220, 0.0220, 0.0020],
      [0.0020, 0.0020, 0.0, 0.0020, 0.0020, 0.0020]]
  C: [[-0.0312, -0.0520, 0.0, 0.0, 0.0, 0.0],
      [0.0208, 0.0, 0.0, 0.0, 0.0, 0.0],
      [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
      [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
      [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
      [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]
  g: [7.4528, 3.5433, 0.0, 0.0, 0.0, 0.0]
  tau: [7.7023, 3.7665, 0.4200, 0.0091, 0.0086, 0.0010]

# The same, unrounded (re-derived independently: numpy, sympy and Pinocchio agree to 1e-14).
unrounded:
  M11: 1.2237665680
  M12: 0.9716332840
  g12: [7.4528191353, 3.5432563357]
  tau: [7.7023057847, 3.7665096641, 0.42, 0.00908, 0.0086, 0.001]
  # tau with ddq = 0: C(q, dq) dq + g(q), what a steady input at the seed state gives
  coriolis_plus_gravity: [7.43097914, 3.54741634, 0.0, 0.0, 0.0, 0.0]
  # gravity [0, 0, -9.81] instead of the document's [0, -9.81, 0]
  g_vertical: [0.0, 0.0, -41.202, 0.0, 0.0, 0.0]

# config/seed_robot_rigid.yaml (link 5's CoM offset turning with the link), Pinocchio 4.1.0.
rigid:
  M: [[1.1974, 0.9543, 0.0, 0.0193, 0.0178, 0.0020],
      [0.9543, 0.7831, 0.0, 0.0283, 0.0268, 0.0020],
      [0.0, 0.0, 4.2, 0.0, 0.0, 0.0],
      [0.0193, 0.0283, 0.0, 0.0415, 0.0400, 0.0020],
      [0.0178, 0.0268, 0.0, 0.0400, 0.0400, 0.0020],
      [0.0020, 0.0020, 0.0, 0.0020, 0.0020, 0.0020]]
  g: [6.20896132, 2.29939852, 0.0, -1.24385782, -1.24385782, 0.0]
  tau: [6.45077651, 2.52065039, 0.42, -1.21947782, -1.21995782, 0.001]
  # with dq3..dq6 = 0.1 instead of 0
  tau12_moving_wrist: [6.43681405, 2.50884793]
