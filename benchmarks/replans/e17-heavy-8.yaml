# A replan of the loop study's episode 17 (two towers among 20 objects, the heavy fault level,
# seed 500017): the state the robot believed after its faults, and the shapes it believed
# (wrong answers among them, as the episode's faults gave).  In the episode INT ran past its 15 s cap on it.
name: replan-two-towers-e17-heavy-8
grid: {rows: 8, cols: 6}
objects:
  o02: {shape: tube_r20, at: loc_1x1, orientation: vert}
  o03: {shape: aluprofil_s40_100_gray, at: loc_4x4, orientation: horiz_x}
  o04: {shape: nut_m20, at: loc_6x0, orientation: vert}
  o07: {shape: tube_r20, at: o04, orientation: vert}
  o09: {shape: nut_m30, at: loc_1x2, orientation: horiz_y}
  o10: {shape: tube_r20, at: o09, orientation: horiz_x}
  o14: {shape: nut_m20, at: loc_1x4, orientation: horiz_y}
  o16: {shape: nut_m30, at: loc_3x4, orientation: vert}
  sco1: {shape: aluprofil_s40_100_black, at: loc_0x5, orientation: vert}
  sco10: {shape: bolt_m20_100, at: loc_4x0, orientation: horiz_y}
  sco11: {shape: nut_m20, at: loc_5x4, orientation: horiz_x}
  sco12: {shape: bolt_m20_100, at: loc_0x3, orientation: horiz_y}
  sco2: {shape: bolt_m20_100, at: loc_0x2, orientation: horiz_x}
  sco3: {shape: nut_m20, at: loc_7x1, orientation: horiz_x}
  sco4: {shape: bolt_m20_100, at: loc_2x4, orientation: vert}
  sco5: {shape: bolt_m20_100, at: loc_2x1, orientation: horiz_x}
  sco6: {shape: tube_r20, at: loc_2x0, orientation: horiz_y}
  sco7: {shape: nut_m30, at: loc_3x2, orientation: horiz_x}
  sco8: {shape: aluprofil_s40_100_black, at: loc_4x5, orientation: horiz_y}
  sco9: {shape: tube_r20, at: loc_4x3, orientation: horiz_x}
goal:
- below: [loc_1x2, o09]
- below: [o09, o10]
- below: [o10, o02]
- below: [o02, o14]
- below: [loc_6x0, o04]
- below: [o04, o07]
- below: [o07, o16]
- below: [o16, o03]
max_steps: 12
