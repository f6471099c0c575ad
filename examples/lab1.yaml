# Instance 1 with a lab's own objects (examples/catalogues/my-lab.yaml): a
# standing can at the front, in front of a box; a lying can on the right.
# Move the box to the centre.  seeplan plan examples/lab1.yaml --catalogue examples/catalogues/my-lab.yaml
name: lab1
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: box_50, at: loc_0x1, orientation: vert}
  sco1: {shape: can_330, at: loc_0x0, orientation: vert}
  sco2: {shape: can_330, at: loc_2x2, orientation: horiz_x}
goal:
  - below: [loc_2x1, obj1]
max_steps: 3
