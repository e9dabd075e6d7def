# expect: folds back onto itself
# expect-line: 22
# expect-column: 23
# A sharp corner folded to 179.9 degrees: the tube (D = 10 mm) lies on itself along
# (D/2) tan(179.9/2 degrees) = 5.73 m of each 1 m leg. Reported at the corner point.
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
    path: [[0, 0, 0], [L, 0, 0], [L - L*cos(0.1*pi/180), L*sin(0.1*pi/180), 0]]
    max_element_length: L/20
    ends: {inlet: fixed, outlet: fixed}
