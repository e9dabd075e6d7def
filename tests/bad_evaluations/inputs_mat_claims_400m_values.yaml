# Issue 13: a 3 kB .mat whose A claims 400 000 000 x 1 doubles: refused before any allocation.
cmfm_control: 1
plants:
  stage: {state_space: inputs_mat_claims_400m_values.mat}
transmissibility: {input: a0, output: a1}
region_of_interest_hz: [150, 200]
frequency_range_hz: [1, 2000]
strategies:
  - {name: passive, plant: stage, actuation_hz: 175, reference: unity}
