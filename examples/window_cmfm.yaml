# window_cmfm.yaml: the window-shaped Coriolis tube of van de Ridder (2015), ch. 2 (Fig. 2.2),
# with two twist actuators and two displacement sensors, filled with air.
#
#   cmfm check examples/window_cmfm.yaml
#   cmfm modes examples/window_cmfm.yaml --count 8
#   cmfm modes examples/window_cmfm.yaml --json            # effective modal masses per casing direction
#   cmfm modes examples/window_cmfm.yaml --set W=0.10 --set H=0.08     # sweep the design
#   cmfm export examples/window_cmfm.yaml --matrices out/
#   cmfm shapes examples/window_cmfm.yaml --vtu shapes/          # ParaView: open shapes/modes.pvd
#   cmfm coriolis examples/window_cmfm.yaml --mode drive --sensors s1,s2 --flow 1e-3
#
# Axes as in the thesis (Fig. 2.2): the window lies in the x-z plane, z up; the sensors measure y
# (out of the plane). The tube leaves the casing at the left foot (-W/2, 0, 0), rises to the top,
# crosses the top tube and comes down to the right foot (W/2, 0, 0); both feet are clamped to the
# casing. The casing motion a0 is imposed at the origin, between the feet (thesis Fig. 2.11(a)).
#
# Where the numbers come from
# ---------------------------
# The thesis prints neither the tube nor the window dimensions of its SPACAR model. It gives:
#   * the tube: App. C (the patent text) describes the per se known window as "a stainless steel
#     tube with an outer diameter of approximately 0.7 mm and a wall thickness of approximately
#     0.1 mm"; ch. 6 (Fig. 6.2) scales the reference meter as L = 8.9 d^(1/2), 0.2 m of tube for
#     that tube's 0.5 mm bore (this window has 0.27 m). So: D = 0.7 mm, wall 0.1 mm, AISI 316
#     (E = 193 GPa, nu = 0.3, 8000 kg/m^3: handbook values, the thesis prints none).
#   * the fluid: Table 2.1 and Fig. 2.3 are for a tube filled with air: air, 1.2 kg/m^3, at zero
#     gauge pressure and zero flow.
#   * no lumped masses: the reference instrument drives the tube with Lorentz forces on a current
#     induced in the tube itself (magnet yoke and transformer cores fixed to the frame, App. C and
#     Fig. 4.12) and reads it with optical sensors (Fig. 2.1), so nothing is mounted on the tube and
#     the model has no rigid bodies.
#   * the targets, Table 2.1 (model column): 39.7 Hz swing (Coriolis) mode, 60.3 Hz in-plane mode,
#     87.0 Hz twist (actuation) mode.
#
# The window itself (W, H, R) is therefore chosen, not taken from the thesis. For a slender tube
# the frequencies scale as sqrt(EI/m')/size^2 and their ratios depend on the shape only:
#   * W/H sets f_twist/f_swing. The printed ratio 87.0/39.7 = 2.19 needs W/H = 0.957 (with R = 5 mm).
#   * the overall size then sets f_swing = 39.7 Hz: W = 89.5 mm, H = 93.5 mm.
#   * R = 5 mm (about 7 D) is an ordinary bend radius for a 0.7 mm tube; the corner radius changes
#     the ratios only weakly (R = 3 mm or 8 mm moves them by 1 to 2 %).
# These two modes were fitted because they make the meter: the flow sensitivity depends on
# f_swing and f_twist (thesis Eq. 2.13). The in-plane mode does not move the sensors and was not
# fitted; it comes out at 64.7 Hz, 7 % above the 60.3 Hz in Table 2.1. With a plain inverted U no
# W/H and R bring f_inplane/f_swing down to the printed 1.52: it stays between 1.60 and 1.73 for
# W/H = 0.9 to 1.5 and R/H = 0.03 to 0.22. The real instrument hangs its loop from central inlet
# and outlet tubes (App. C, Fig. C.1), which this simple window leaves out.
#
# Computed (h_el = 2 mm, 16 elements per bend; 32 per bend changes f1..f3 by 2e-5 to 4e-5,
# h_el = 0.5 mm by less than 1e-6):
#   mode 1  39.68 Hz  swing (Coriolis):  effective mass in y and Rx only       Table 2.1: 39.7
#   mode 2  64.71 Hz  in-plane:          effective mass in x and Ry only                  60.3
#   mode 3  87.00 Hz  twist (actuation): effective inertia in Rz only                      87.0
# (docs/examples.md has the full output and the checks.)
#
# Signals (thesis Eq. 2.6, 2.15, 2.16): the actuators act1, act2 push the top tube in +y at
# x = +r_act and x = -r_act, reacting on the casing; the input M_act weighs them +-1/(2 r_act),
# so that it is a moment about z (the twist axis) in N m. The sensors s1 (x = +r_s) and s2
# (x = -r_s) measure the y displacement of the top tube relative to the casing at the same
# place; y_act = (s1 - s2)/2 (twist), y_cor = (s1 + s2)/2 (swing).
cmfm_model: 1

parameters:
  D: 0.7e-3          # tube outer diameter [m] (thesis App. C)
  t: 0.1e-3          # tube wall [m] (thesis App. C)
  W: 0.0895          # window width, centre line to centre line [m] (chosen, see above)
  H: 0.0935          # window height, casing to the top tube's centre line [m] (chosen)
  R: 5e-3            # bend radius of the two top corners [m] (chosen)
  r_act: 3*W/8       # actuators at x = +-r_act on the top tube [m] (chosen)
  r_s: W/4           # sensors at x = +-r_s on the top tube [m] (chosen)
  h_el: 2e-3         # maximum element length on straight parts [m]
  n_bend: 16         # elements per 90 degree bend
  Q: 1000            # modal quality factor of every mode

materials:
  aisi316: {E: 193e9, nu: 0.3, density: 8000}

sections:
  tube: {outer_diameter: D, wall: t}

fluids:
  air: {density: 1.2, pressure: 0}      # Table 2.1 is for a tube filled with air

operating_point: {mass_flow: 0}

tubes:
  window:
    section: tube
    material: aisi316
    fluid: air
    path: [[-W/2, 0, 0], [-W/2, 0, H], [W/2, 0, H], [W/2, 0, 0]]
    bend_radius: R
    elements_per_bend: n_bend
    max_element_length: h_el
    ends: {inlet: casing, outlet: casing}
    # Arc length from the inlet foot to the middle of the top tube: (H - R) + pi R/2 + (W/2 - R).
    points:
      act1: {arc_length: H - 2*R + pi*R/2 + W/2 + r_act}
      act2: {arc_length: H - 2*R + pi*R/2 + W/2 - r_act}
      s1: {arc_length: H - 2*R + pi*R/2 + W/2 + r_s}
      s2: {arc_length: H - 2*R + pi*R/2 + W/2 - r_s}

# Points of the casing beside the transducers. A casing point at a given position cannot be
# written directly (an attachment {point: casing, offset: ...} is refused), so these are nodes
# attached to the casing: they move with the imposed casing motion, rotations included.
nodes:
  casing_act1: [r_act, 0, H]
  casing_act2: [-r_act, 0, H]
  casing_s1: [r_s, 0, H]
  casing_s2: [-r_s, 0, H]

casing:
  reference_point: [0, 0, 0]
  attach: [casing_act1, casing_act2, casing_s1, casing_s2]

actuators:
  act1: {between: [window.act1, casing_act1], direction: [0, 1, 0]}
  act2: {between: [window.act2, casing_act2], direction: [0, 1, 0]}

sensors:
  s1: {relative: [window.s1, casing_s1], direction: [0, 1, 0]}
  s2: {relative: [window.s2, casing_s2], direction: [0, 1, 0]}

inputs:
  M_act: {act1: 1/(2*r_act), act2: -1/(2*r_act)}    # thesis Eq. 2.6 with r_M = 2 r_act

outputs:
  y_act: {s1: 0.5, s2: -0.5}                        # thesis Eq. 2.15
  y_cor: {s1: 0.5, s2: 0.5}                         # thesis Eq. 2.16

# The meter is driven in its twist mode by M_act: `--mode drive` picks the mode M_act excites most.
drive: M_act

damping:
  modal: {Q: Q}
