# two_dof.yaml: the 2-DOF Coriolis meter of van de Ridder (2015), App. B / ch. 6 (Fig. B.1, 6.1):
# a rigid fluid-conveying tube on springs, with plug flow.
#
#   cmfm check examples/two_dof.yaml
#   cmfm modes examples/two_dof.yaml --flow 0
#   cmfm modes examples/two_dof.yaml --flow 0 --set Lk=0.3      # the closed forms below still hold
#   cmfm export examples/two_dof.yaml --matrices out/           # M, K, C1 on (y1, z1, theta1)
#
# The model (App. B): a rigid tube of length L along x, centre at the origin, moves in the x-y
# plane: y1 (translation along y of its centre) and theta1 (rotation about z). Two springs k act
# along y at x = -Lk/2 and x = +Lk/2 between the tube and the surroundings (Fig. B.3); the
# surroundings (casing) move with y0 and theta0 about the origin. The fluid, density rho_f in the
# bore A_f = pi d^2/4, flows along +x as a frictionless plug (B.8: Phi_m = rho_f A_f u). No
# structural damping (App. B: high Q). Eq. B.12 with u' = 0:
#
#   [m + rho_f A_f L, 0; 0, J + rho_f A_f L^3/12] [y1''; theta1''] + Phi_m [0, L; -L, 0] [y1'; theta1']
#     + [2k, 0; 0, k Lk^2/2] [y1; theta1] = [Fy + 2k y0; M_theta + k Lk^2 theta0/2],   J = m L^2/12,
#
# and the sensors (B.14) s1 = (y1 + r theta1) - (y0 + r theta0), s2 = (y1 - r theta1) - (y0 - r theta0).
#
# How it is built
# ---------------
#   * the rigid tube: two tube elements, inlet_end -> centre -> outlet_end, whose end nodes are
#     slaves of rigid links to `centre`. Their motion is exactly rigid, and the consistent mass of
#     a rigid motion is exact: m + rho_f A_f L and J + rho_f A_f L^3/12 = (m + rho_f A_f L) L^2/12
#     come out of the section and the density with no discretisation error. rotary_inertia is off:
#     App. B's J = m L^2/12 has no cross-section rotary inertia (it would raise J by 1.4e-5).
#   * the DOFs: `centre` is fixed in ux, rx, ry. Free are centre.uy = y1, centre.rz = theta1 and
#     centre.uz, the tube's translation along z on the closure stubs' axial stiffness (below): it
#     is decoupled from y1 and theta1 in M, K and C1 and lies far above them (about 170 kHz; `cmfm
#     modes` lists at most DOFs - 1 = 2 modes and does not show it).
#   * the springs: bushings from casing-attached anchors to `centre`, stiffness k along y only,
#     acting at (-Lk/2, 0, 0) and (+Lk/2, 0, 0); they may lie outside the tube (Lk > L here).
#   * the flow path is closed: App. B's fluid forces (B.4-B.9) are the rate of change of the
#     momentum of the fluid inside the tube, which is right when the fluid enters and leaves with
#     no transverse velocity, i.e. from and to fixed pipes (Fig. B.1: "stiffness is mainly the
#     effect of the connection tubes"). cmfm's tube elements carry Phi (2 int N^T N') with the
#     momentum flux through open ends; a free-ended rigid tube alone would give
#     C1 = [0, 2L; 0, 0] instead of B.12's [0, L; -L, 0]. Two closure stubs, tube elements 1 um
#     long along z with the tube's bore and water, no structural mass and (almost) no bending or
#     torsional stiffness, lead the flow from a casing point up into the inlet end and from the
#     outlet end down to a casing point. Their end terms +E_in^T E_in - E_out^T E_out make
#     C1 = [0, L; -L, 0] on (y1, theta1) exactly, whatever their length (their tips cannot
#     rotate about x, so they add no other Coriolis term). `cmfm export` shows it.
#   * the stubs' centrifugal term -P int(v'^2) (P = Phi^2/(rho_f A_f)) is large for a 1 um stub,
#     but the fluid turning at the two 90 degree joints pulls the tube up with 2P, the stubs carry
#     it as tension P, and their geometric stiffness cancels it: N2 on y1 is zero. What remains
#     is N2 = -L/(rho_f A_f) = -1020.6 per (kg/s)^2 on theta1: the rigid tube is pulled apart by
#     the same kink forces (tension P), but elements between rigidly linked nodes get no axial
#     force and so no geometric stiffness (a cmfm limitation). It lowers f2 by 1.5e-7 at 1e-5 kg/s
#     and 1.5e-5 at 1e-4 kg/s; B.12 has no such term. Coriolis checks should use small flows.
#
# Parameters (App. B prints none; ch. 6 gives only the scaling m ~ d^2 L, k ~ d^4/L^3)
# -----------------------------------------------------------------------------------
#   * tube: stainless, 0.7 mm x 0.1 mm (the tube of App. C), rho_s = 8000 kg/m^3, so d = 0.5 mm;
#   * L = 0.2 m: ch. 6, Fig. 6.2 scales the reference meter's tube length as L = 8.9 d^(1/2),
#     8.9 * sqrt(0.5e-3) = 0.199 m;
#   * water, rho_f = 998 kg/m^3 (ch. 6);
#   * k and Lk chosen so that the two modes are the reference meter's Coriolis (swing, 39.7 Hz)
#     and actuation (twist, 87.0 Hz) modes of Table 2.1, which this model stands for (ch. 6.1.1):
#     k = (m + rho_f A_f L) w1^2 / 2 = 10.602 -> 10.6 N/m, Lk = alpha L / sqrt(3) with
#     alpha = 87.0/39.7 = 2.1914 -> 0.253 m;
#   * r = 0.05 m (sensors at x = +-r), actuators at the tube ends (r_act = L/2): chosen.
#
# Closed forms for these values (B.13)
# ------------------------------------
#   m = rho_s pi (D^2 - d^2)/4 L = 3.01593e-4 kg     rho_f A_f L = 3.91914e-5 kg    (sum 3.40784e-4 kg)
#   J + rho_f A_f L^3/12 = 1.135948e-6 kg m^2
#   w1 = sqrt(2k/(m + rho_f A_f L))                  = 249.41821 rad/s   f1 = 39.696142 Hz
#   w2 = sqrt((k Lk^2/2)/(J + rho_f A_f L^3/12))     = 546.48635 rad/s   f2 = 86.976004 Hz
#   alpha = w2/w1 = sqrt(3) Lk/L = 2.191044
# With stubs of l_c = 1e-6 m, `cmfm modes --flow 0` gave -2.1e-7 and -6.4e-7 from these: the water
# in the two closure stubs, (26/35) rho_f A_f l_c = 1.46e-10 kg on the tube ends (with it in the
# formulas the match was 1e-12). The stubs are now 1e-9 m long, which scales that error to 2e-10
# and 6e-10, inside the 1e-9 that issue 4 asks of Eq. B.13.
#
# Flow sensitivity for these values (App. B.3), at the operating point Phi_m = 1e-5 kg/s (36 g/h):
#   translational actuation (B.23, B.26, B.27): dphi1 = 1.85730e-4 rad, dt1 = dphi1/w1 = 7.44654e-7 s
#   rotational actuation    (B.30, B.31, B.32): dphi2 = 5.42591e-4 rad, dt2 = dphi2/w2 = 9.92872e-7 s
# The phase difference reads the actuated mode in the denominator: B.23 uses
# 2 Im(s1 - s2)/Re(s1 + s2) (translation actuated), B.30 uses 2 Im(s1 + s2)/Re(s1 - s2) (rotation
# actuated, the ch. 2 convention of the outputs below: y_act = (s1 - s2)/2 = r theta1,
# y_cor = (s1 + s2)/2 = y1).
cmfm_model: 1

parameters:
  L: 0.2             # rigid tube length [m]
  D: 0.7e-3          # tube outer diameter [m]
  t: 0.1e-3          # tube wall [m]; bore d = D - 2t
  rho_s: 8000        # tube wall density [kg/m^3]
  rho_f: 998         # fluid (water) density [kg/m^3]
  k: 10.6            # each spring [N/m]
  Lk: 0.253          # distance between the springs [m]
  r: 0.05            # sensors at x = +-r [m]
  r_act: L/2         # actuators at x = +-r_act [m]
  l_c: 1e-9          # length of the two flow-closure stubs [m]

materials:
  tube_wall: {E: 193e9, nu: 0.3, density: rho_s}     # E is irrelevant: the tube is rigid
  massless: {E: 200e9, nu: 0.3, density: 0}

sections:
  tube: {outer_diameter: D, wall: t}
  # closure stub: axially stiff (E A / l_c = 2e11 N/m), no bending or torsional stiffness to speak
  # of (12 E I / l_c^3 = 2.4e-13 N/m, G J / l_c = 8e-32 N m), the tube's bore.
  stub: {area: 1e-9, Iy: 1e-52, Iz: 1e-52, J: 1e-52, bore_area: pi*(D - 2*t)^2/4}

fluids:
  water: {density: rho_f, pressure: 0}

operating_point: {mass_flow: 1e-5}

nodes:
  centre: [0, 0, 0]
  inlet_end: [-L/2, 0, 0]
  outlet_end: [L/2, 0, 0]
  supply: [-L/2, 0, -l_c]          # casing points where the flow comes from and goes to
  drain: [L/2, 0, -l_c]
  spring_1_anchor: [-Lk/2, 0, 0]   # casing points of the springs
  spring_2_anchor: [Lk/2, 0, 0]
  s1_casing: [r, 0, 0]             # casing points beside the sensors and actuators (a casing
  s2_casing: [-r, 0, 0]            # point at a position must be a casing-attached node)
  act1_casing: [r_act, 0, 0]
  act2_casing: [-r_act, 0, 0]

elements:
  inlet_stub: {type: tube, nodes: [supply, inlet_end], section: stub, material: massless, fluid: water}
  tube_1: {type: tube, nodes: [inlet_end, centre], section: tube, material: tube_wall, fluid: water, rotary_inertia: false}
  tube_2: {type: tube, nodes: [centre, outlet_end], section: tube, material: tube_wall, fluid: water, rotary_inertia: false}
  outlet_stub: {type: tube, nodes: [outlet_end, drain], section: stub, material: massless, fluid: water}

rigid_links:
  rigid_inlet: {master: centre, slave: inlet_end}
  rigid_outlet: {master: centre, slave: outlet_end}

supports:
  centre: [ux, rx, ry]             # free: uy = y1, rz = theta1 (and uz, see above)

bushings:
  spring_1: {nodes: [spring_1_anchor, centre], stiffness: [0, k, 0, 0, 0, 0], location: [-Lk/2, 0, 0]}
  spring_2: {nodes: [spring_2_anchor, centre], stiffness: [0, k, 0, 0, 0, 0], location: [Lk/2, 0, 0]}

casing:
  reference_point: [0, 0, 0]       # theta0 is taken about the tube centre, as in B.14
  attach: [supply, drain, spring_1_anchor, spring_2_anchor, s1_casing, s2_casing, act1_casing, act2_casing]

actuators:
  act1: {between: [{point: centre, offset: [r_act, 0, 0]}, act1_casing], direction: [0, 1, 0]}
  act2: {between: [{point: centre, offset: [-r_act, 0, 0]}, act2_casing], direction: [0, 1, 0]}

sensors:
  s1: {relative: [{point: centre, offset: [r, 0, 0]}, s1_casing], direction: [0, 1, 0]}
  s2: {relative: [{point: centre, offset: [-r, 0, 0]}, s2_casing], direction: [0, 1, 0]}

inputs:
  F_y: {act1: 0.5, act2: 0.5}                       # force along y on the tube [N]
  M_theta: {act1: 1/(2*r_act), act2: -1/(2*r_act)}  # moment about z [N m]

outputs:
  y_act: {s1: 0.5, s2: -0.5}       # = r theta1 - r theta0 (rotational actuation mode)
  y_cor: {s1: 0.5, s2: 0.5}        # = y1 - y0
