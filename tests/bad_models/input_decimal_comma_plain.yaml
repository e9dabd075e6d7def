# expect: 7.8e3? The decimal separator is a point
# expect-line: 14
# expect-column: 14
# A plain (unquoted) decimal comma in a block mapping: 7,8e3 would give 8000.
cmfm_model: 1
parameters:
  L: 1.0
  D: 10e-3
  t: 1e-3
materials:
  steel:
    E: 200e9
    nu: 0.3
    density: 7,8e3
sections:
  pipe: {outer_diameter: D, wall: t}
fluids:
  water: {density: 1000, pressure: 0}
tubes:
  pipe:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [L, 0, 0]]
    max_element_length: L/20
    ends: {inlet: fixed, outlet: fixed}
