# Instance 3: stack everything at the front right; the nut there must move
# aside, then two lying profiles and a standing bolt on top.
name: instance3
grid: {rows: 5, cols: 3}
objects:
  sco1: {shape: nut_m20, at: loc_0x0, orientation: vert}
  obj1: {shape: aluprofil_f20_100_gray, at: loc_3x1, orientation: horiz_x}
  obj2: {shape: aluprofil_f20_100_black, at: loc_2x2, orientation: horiz_y}
  obj3: {shape: bolt_m20_100, at: loc_4x0, orientation: horiz_x}
goal:
  - below: [loc_0x0, obj1]
  - below: [loc_0x0, obj2]
  - below: [loc_0x0, obj3]
max_steps: 4
