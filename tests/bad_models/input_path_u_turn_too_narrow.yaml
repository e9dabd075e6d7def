# expect: folds back onto itself
# expect-line: 22
# expect-column: 23
# A U-turn of two sharp 90 degree corners 8 mm apart: the legs of a 10 mm tube overlap
# (each corner's mitre needs D/2 = 5 mm of the 8 mm middle segment).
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
    path: [[0, 0, 0], [L, 0, 0], [L, 8e-3, 0], [0, 8e-3, 0]]
    max_element_length: L/20
    ends: {inlet: fixed, outlet: fixed}
