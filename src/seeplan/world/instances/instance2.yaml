# Instance 2: objects far apart; move the bolt to the centre.
name: instance2
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: bolt_m20_100, at: loc_0x0, orientation: horiz_y}
  sco1: {shape: nut_m20, at: loc_4x2, orientation: vert}
  sco2: {shape: aluprofil_f20_100_gray, at: loc_4x0, orientation: horiz_x}
goal:
  - below: [loc_2x1, obj1]
max_steps: 3
