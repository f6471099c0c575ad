# Two bolts to stack over loc_4x1: no plan exists, because neither bolt offers
# the other a top to stand on.  seeplan plan examples/twobolts.yaml --explain
name: twobolts
objects:
  b1: {shape: bolt_m20_100, at: loc_0x0, orientation: vert}
  b2: {shape: bolt_m20_100, at: loc_0x2, orientation: horiz_x}
goal:
  - below: [loc_4x1, b1]
  - below: [loc_4x1, b2]
max_steps: 3
