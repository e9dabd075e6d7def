# warning: bring a flow fraction of 1 but those that start there take 0.9
# warning-line: 17
# warning-column: 3
# A feed tube (fraction 1) splits at node 'split' into branches of 0.7 and 0.2 that join again
# at 'join' before the outlet tube: a tenth of the flow is lost at 'split' (and found at 'join').
cmfm_model: 1
parameters:
  D: 10e-3
  t: 1e-3
materials:
  steel: {E: 200e9, nu: 0.3, density: 7800}
sections:
  pipe: {outer_diameter: D, wall: t}
fluids:
  water: {density: 1000, pressure: 0}
nodes:
  split: [0, 0, 0]
  join: [1, 0, 0]
tubes:
  feed:
    section: pipe
    material: steel
    fluid: water
    path: [[-0.5, 0, 0], [0, 0, 0]]
    max_element_length: 0.05
    ends: {inlet: fixed, outlet: split}
  upper:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [0, 0, 0.1], [1, 0, 0.1], [1, 0, 0]]
    max_element_length: 0.05
    flow_fraction: 0.7
    ends: {inlet: split, outlet: join}
  lower:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [0, 0, -0.1], [1, 0, -0.1], [1, 0, 0]]
    max_element_length: 0.05
    flow_fraction: 0.2
    ends: {inlet: split, outlet: join}
  drain:
    section: pipe
    material: steel
    fluid: water
    path: [[1, 0, 0], [1.5, 0, 0]]
    max_element_length: 0.05
    ends: {inlet: join, outlet: fixed}
