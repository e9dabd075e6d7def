# dual_u_tube.yaml: a dual-tube Coriolis meter. Two inverted U-tubes side by side (in the planes
# y = +g and y = -g), fed by a manifold at each foot that splits the flow in halves; a drive
# between the tubes at their apex and two pick-offs between them on the legs. This is the layout
# of most industrial CMFMs (the tubes in antiphase are balanced: no reaction on the casing).
#
#   cmfm modes examples/dual_u_tube.yaml                      # labels: antiphase / in-phase, swing / twist
#   cmfm coriolis examples/dual_u_tube.yaml --mode drive --sensors pick_in,pick_out --flow 0.1
#   cmfm shapes examples/dual_u_tube.yaml --modes drive,near:200 --vtu shapes/
#
# Axes: the U-tubes lie in x-z planes, z up; the flow enters at the left manifold (x = -W/2), runs
# through both tubes and leaves at the right one (x = +W/2). Each manifold is a short feed tube
# from the casing (clamped at its far end) and a stiff splitter along y to the two tube feet.
# The dimensions are those of a small meter for water (chosen, not from the thesis): 6 mm
# stainless tubes with a 0.5 mm wall, 120 mm wide and 150 mm tall, 20 mm bends, 30 mm between the
# tube planes. The drive acts at the apex, where the symmetric swing has its largest motion and
# the antisymmetric twist none, so the drive mode is the antiphase swing and its Coriolis mode the
# antiphase twist (the roles are reversed from the window example, which drives the twist).
cmfm_model: 1

parameters:
  D: 6e-3            # tube outer diameter [m]
  t: 0.5e-3          # tube wall [m]
  W: 0.12            # distance between the legs, centre line to centre line [m]
  H: 0.15            # height of the apex above the manifolds [m]
  R: 0.02            # bend radius of the two upper corners [m]
  g: 0.015           # each tube's distance from the middle plane y = 0 [m]
  F: 0.03            # length of the feed tubes from the casing to the splitters [m]
  z_p: 0.06          # height of the pick-offs on the legs [m]
  h_el: 5e-3         # maximum element length [m]
  L_u: 2*(H - R) + (W - 2*R) + pi*R    # length of one U-tube [m]

materials:
  steel: {E: 193e9, nu: 0.3, density: 8000}

sections:
  tube: {outer_diameter: D, wall: t}
  manifold: {outer_diameter: 16e-3, wall: 3e-3}    # stiff: the splitters and the feed tubes

fluids:
  water: {density: 998, pressure: 0}

operating_point: {mass_flow: 0}

nodes:
  inlet_split: [-W/2, 0, 0]
  outlet_split: [W/2, 0, 0]

tubes:
  feed_in:
    {section: manifold, material: steel, fluid: water, path: [[-W/2, 0, -F], [-W/2, 0, 0]],
     max_element_length: F, ends: {inlet: casing, outlet: inlet_split}}
  split_a:
    {section: manifold, material: steel, fluid: water, path: [[-W/2, 0, 0], [-W/2, g, 0]], flow_fraction: 0.5,
     max_element_length: g, ends: {inlet: inlet_split}, points: {end: {arc_length: g}}}
  split_b:
    {section: manifold, material: steel, fluid: water, path: [[-W/2, 0, 0], [-W/2, -g, 0]], flow_fraction: 0.5,
     max_element_length: g, ends: {inlet: inlet_split}, points: {end: {arc_length: g}}}
  tube_a:
    section: tube
    material: steel
    fluid: water
    flow_fraction: 0.5
    path: [[-W/2, g, 0], [-W/2, g, H], [W/2, g, H], [W/2, g, 0]]
    bend_radius: R
    max_element_length: h_el
    ends: {inlet: split_a.end}
    points:
      pick_in: {arc_length: z_p}
      apex: {arc_length: L_u/2}
      pick_out: {arc_length: L_u - z_p}
      foot: {arc_length: L_u}
  tube_b:
    section: tube
    material: steel
    fluid: water
    flow_fraction: 0.5
    path: [[-W/2, -g, 0], [-W/2, -g, H], [W/2, -g, H], [W/2, -g, 0]]
    bend_radius: R
    max_element_length: h_el
    ends: {inlet: split_b.end}
    points:
      pick_in: {arc_length: z_p}
      apex: {arc_length: L_u/2}
      pick_out: {arc_length: L_u - z_p}
      foot: {arc_length: L_u}
  join_a:
    {section: manifold, material: steel, fluid: water, path: [[W/2, g, 0], [W/2, 0, 0]], flow_fraction: 0.5,
     max_element_length: g, ends: {inlet: tube_a.foot, outlet: outlet_split}}
  join_b:
    {section: manifold, material: steel, fluid: water, path: [[W/2, -g, 0], [W/2, 0, 0]], flow_fraction: 0.5,
     max_element_length: g, ends: {inlet: tube_b.foot, outlet: outlet_split}}
  feed_out:
    {section: manifold, material: steel, fluid: water, path: [[W/2, 0, 0], [W/2, 0, -F]],
     max_element_length: F, ends: {inlet: outlet_split, outlet: casing}}

casing:
  reference_point: [0, 0, 0]

# The drive pushes the tubes apart at the apex (a force pair: it reacts on the other tube, not on
# the casing); each pick-off reads the tubes' relative motion in y.
actuators:
  drive: {between: [tube_a.apex, tube_b.apex], direction: [0, 1, 0]}

sensors:
  pick_in: {relative: [tube_a.pick_in, tube_b.pick_in], direction: [0, 1, 0]}
  pick_out: {relative: [tube_a.pick_out, tube_b.pick_out], direction: [0, 1, 0]}

drive: drive

damping:
  modal: {Q: 1000}
