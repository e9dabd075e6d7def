# expect: contains a NUL character (\0) after '1.0'
# expect-line: 7
# expect-column: 6
# A NUL inside a number: muparser would stop at it and read "1.0\0+5" as 1.
cmfm_model: 1
parameters:
  L: "1.0\0+5"
  D: 10e-3
  t: 1e-3
materials:
  steel: {E: 200e9, nu: 0.3, density: 7800}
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
