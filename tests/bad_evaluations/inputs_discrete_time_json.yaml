# Issue 13: a discrete-time state space (sample time dt = 0.001 s), which cmfm-control refuses.
cmfm_control: 1
plants:
  stage: {state_space: inputs_discrete_time_json.json}
transmissibility: {input: a0, output: a1}
region_of_interest_hz: [150, 200]
frequency_range_hz: [1, 2000]
strategies:
  - {name: passive, plant: stage, actuation_hz: 175, reference: unity}
