# A task of your own: the large nut onto the centre cell, with a standing bolt
# in front of it (it blocks the reach) and a lying profile beside it.
# Objects the goal names are the task's; the others are the scene's (any name).
name: my_task
objects:
  nut: {shape: nut_m30, at: loc_0x1, orientation: vert}
  bolt: {shape: bolt_m20_100, at: loc_0x0, orientation: vert}
  profile: {shape: aluprofil_f20_100_gray, at: loc_1x2, orientation: horiz_x}
goal:
  - below: [loc_2x1, nut]
max_steps: 4
