# The RoboCup@Work parts of the paper's era (dimensions in mm, nominal).
# length: along the symmetry (or long) axis; then width and depth.
# round: rolls when lying (no contact face then); top: never | only_vert | always.
name: robocup-at-work
shapes:
  bolt_m20_100:
    length: 112.5
    width: 30
    depth: 30
    round: true
    top: never
    body: {primitive: bolt, head_height: 12.5, shank_diameter: 20}
    color: [161, 163, 168]   # bare steel
  nut_m20:
    length: 18
    width: 30
    depth: 30
    round: true
    top: only_vert
    body: {primitive: hex_prism, inner_diameter: 17.5}
    color: [161, 163, 168]
  nut_m30:
    length: 25.6
    width: 46
    depth: 46
    round: true
    top: only_vert
    body: {primitive: hex_prism, inner_diameter: 26.2}
    color: [161, 163, 168]
  aluprofil_f20_100_gray:
    length: 100
    width: 20
    depth: 20
    round: false
    top: always
    body: {primitive: box}
    color: [184, 186, 191]   # grey anodised
  aluprofil_f20_100_black:
    length: 100
    width: 20
    depth: 20
    round: false
    top: always
    body: {primitive: box}
    color: [33, 33, 36]      # black anodised
  aluprofil_s40_100_gray:
    length: 100
    width: 40
    depth: 40
    round: false
    top: always
    body: {primitive: box}
    color: [184, 186, 191]
  aluprofil_s40_100_black:
    length: 100
    width: 40
    depth: 40
    round: false
    top: always
    body: {primitive: box}
    color: [33, 33, 36]
  tube_r20:
    length: 45
    width: 30
    depth: 30
    round: true
    top: only_vert
    body: {primitive: tube, inner_diameter: 20}
    color: [20, 20, 20]      # black plastic
