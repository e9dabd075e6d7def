# warning: add up to 2, not 1
# warning-line: 17
# warning-column: 3
# Two parallel tubes between the nodes 'inlet' and 'outlet', both with the default flow_fraction
# of 1: twice the meter's flow would pass. Reported at the node where the open inlets start.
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
  inlet: [0, 0, 0]
  outlet: [1, 0, 0]
supports:
  inlet: all
  outlet: all
tubes:
  upper:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [0, 0, 0.1], [1, 0, 0.1], [1, 0, 0]]
    max_element_length: 0.05
    ends: {inlet: inlet, outlet: outlet}
  lower:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [0, 0, -0.1], [1, 0, -0.1], [1, 0, 0]]
    max_element_length: 0.05
    ends: {inlet: inlet, outlet: outlet}
