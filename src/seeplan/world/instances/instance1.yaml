# Instance 1 of Duff, Erdem & Patoglu (2013), reconstructed from the text:
# a standing bolt at the front right, in front of a large nut; a second bolt
# on the left.  Move the nut to the centre of the work area.
name: instance1
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: nut_m30, at: loc_0x1, orientation: vert}
  sco1: {shape: bolt_m20_100, at: loc_0x0, orientation: vert}
  sco2: {shape: bolt_m20_100, at: loc_2x2, orientation: horiz_x}
goal:
  - below: [loc_2x1, obj1]
max_steps: 3
