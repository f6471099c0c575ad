# A lab's own objects: the example of the catalogue file format (README, tests).
name: my-lab
shapes:
  can_330:
    length: 115   # mm along the symmetry (or long) axis, then width and depth
    width: 66
    depth: 66
    round: true    # rolls when lying: no contact face then
    top: only_vert # never | only_vert | always
    body: {primitive: cylinder}
    color: [200, 30, 30]   # sRGB, for rendering and the colour descriptor
    density: 890           # kg/m³: a full 330 ml can, 0.35 kg
  box_50:
    length: 50
    width: 50
    depth: 50
    round: false
    top: always
    body: {primitive: box}
    color: [30, 30, 200]
    density: 500
