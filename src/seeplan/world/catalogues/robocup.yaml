# The RoboCup@Work parts of the paper's era (dimensions in mm, nominal).
# length: along the symmetry (or long) axis; then width and depth.
# round: rolls when lying (no contact face then); top: never | only_vert | always.
# density: kg/m³ (physics); dropout: fraction of depth pixels a Kinect loses on the surface.
name: robocup-at-work
shapes:
  bolt_m20_100:
    length: 112.5
    width: 30
    depth: 30
    round: true
    top: never
    body: {primitive: bolt, head_height: 12.5, shank_diameter: 20}
    color: [160.65, 163.2, 168.3]   # bare steel (the renderer's albedo 0.63, 0.64, 0.66)
    density: 7850   # steel
    dropout: 0.03
  nut_m20:
    length: 18
    width: 30
    depth: 30
    round: true
    top: only_vert
    body: {primitive: hex_prism, inner_diameter: 17.5}
    color: [160.65, 163.2, 168.3]
    density: 7850   # steel
    dropout: 0.03
  nut_m30:
    length: 25.6
    width: 46
    depth: 46
    round: true
    top: only_vert
    body: {primitive: hex_prism, inner_diameter: 26.2}
    color: [160.65, 163.2, 168.3]
    density: 7850   # steel
    dropout: 0.03
  aluprofil_f20_100_gray:
    length: 100
    width: 20
    depth: 20
    round: false
    top: always
    body: {primitive: box}
    color: [183.6, 186.15, 191.25]   # grey anodised
    density: 2700   # aluminium
    dropout: 0.01
  aluprofil_f20_100_black:
    length: 100
    width: 20
    depth: 20
    round: false
    top: always
    body: {primitive: box}
    color: [33.15, 33.15, 35.7]      # black anodised
    density: 2700   # aluminium
    dropout: 0.12
  aluprofil_s40_100_gray:
    length: 100
    width: 40
    depth: 40
    round: false
    top: always
    body: {primitive: box}
    color: [183.6, 186.15, 191.25]
    density: 2700   # aluminium
    dropout: 0.01
  aluprofil_s40_100_black:
    length: 100
    width: 40
    depth: 40
    round: false
    top: always
    body: {primitive: box}
    color: [33.15, 33.15, 35.7]
    density: 2700   # aluminium
    dropout: 0.12
  tube_r20:
    length: 45
    width: 30
    depth: 30
    round: true
    top: only_vert
    body: {primitive: tube, inner_diameter: 20}
    color: [20.4, 20.4, 20.4]      # black plastic
    density: 2700   # aluminium
    dropout: 0.1
