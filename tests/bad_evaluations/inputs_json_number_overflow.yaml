# Issue 13: A is 2 x 2 with the entry 1e400, out of the range of a double (JSON number overflow).
cmfm_control: 1
plants:
  stage: {state_space: inputs_json_number_overflow.json}
transmissibility: {input: a0, output: a1}
region_of_interest_hz: [150, 200]
frequency_range_hz: [1, 2000]
strategies:
  - {name: passive, plant: stage, actuation_hz: 175, reference: unity}
