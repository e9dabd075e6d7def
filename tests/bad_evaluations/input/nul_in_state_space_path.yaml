# expect: contains a NUL character
# expect-line: 8
# expect-column: 25
# A NUL in a file path would cut the path short.
cmfm_control: 1
actuation_hz: 87
plants:
  window: {state_space: "window.json\0.mat"}
  suspended:
    lumped:
      bodies: {casing: 6.5, tube: 5.2e-5}
      springs:
        - {between: [floor, casing], stiffness: 1.25e5, damping: 20}
        - {between: [casing, tube], stiffness: 3.6, damping: 9e-6}
      forces:
        Fa: {on: casing, reaction: floor}
      outputs:
        a1: {acceleration: casing}
        ycor: {displacement: [tube, casing]}
transmissibility: {input: a0, output: ycor}
region_of_interest_hz: [82, 92]
strategies:
  - {name: passive, plant: suspended}
