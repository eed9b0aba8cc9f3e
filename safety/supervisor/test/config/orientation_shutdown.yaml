# Test rules: the defaults, with an orientation error shutting the jets down
# (the default action is land) so the test sees jets_shutdown.
rules:
  orientation_error: {enabled: true, threshold: 0.61, clear_threshold: 0.44, debounce: 0.3, action: jets_shutdown}
