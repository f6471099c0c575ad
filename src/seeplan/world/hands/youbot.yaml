# The packaged hand: a parallel-jaw gripper about the size of the KUKA youBot's,
# and how it reaches (seeplan.world.hand says what each field means).  Millimetres, degrees.
hand:
  name: youbot
  palm_mm: [90, 45, 45]        # along the jaw axis, across it, height
  finger_mm: [45, 20, 10]      # length (down), width, thickness
  max_opening_mm: 70
  opening_margin_mm: 8
  forearm_radius_mm: 30
  forearm_length_mm: 250
  approach_deg: 30             # the line from a youBot's shoulder (0.2 m up, at the table's edge) to the grid's middle
  standoff_mm: 200
  descent_mm: 30               # the path's last stretch is straight down
  speed_mm_s: 250
  carry_height_mm: 400           # between a pick and a place: above any stack of the grid
  carry_speed_mm_s: 750
  grasp_depth_mm: 12
  tip_clearance_mm: 3
