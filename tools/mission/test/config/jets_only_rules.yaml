# Safety rules for the jets-only mission test (no estimators, no flight
# controller): the rules on their outputs are disabled, everything else is the
# default (safety/rules/config/safety_defaults.yaml).
critical_nodes: [jet_control]
rules:
  estimator_stale:           {enabled: false}
  estimator_unhealthy:       {enabled: false}
  imu_estimate_disagreement: {enabled: false}
  thrust_mismatch:           {enabled: false}
  # Heartbeats are wall-clock, and this small graph runs ~4x faster than real
  # time: 0.5 s of simulated time can pass between two heartbeats and trip the
  # rule (seen: jets_shutdown on node_heartbeat[/jet_control] at start-up).
  node_heartbeat:            {enabled: false}
