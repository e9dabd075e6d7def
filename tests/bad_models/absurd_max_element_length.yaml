# expect: about 1e+300 elements (limit 2e+05)
# expect-line: 22
# expect-column: 25
# A ratio beyond the range of an integer (found by libFuzzer: the count was cast to long).
cmfm_model: 1
parameters:
  L: 1.0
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
    max_element_length: 1e-300
    ends: {inlet: fixed, outlet: fixed}
