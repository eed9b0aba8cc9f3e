# Test rules with an invalid field: configure must fail and name it.
rules:
  rope_tension: {threshold: 450.0, clear_threshold: 500.0}
