# expect: 87.5? The decimal separator is a point
# expect-line: 6
# expect-column: 15
# A decimal comma in a quoted number of the evaluation file.
cmfm_control: 1
actuation_hz: "87,5"
plants:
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
