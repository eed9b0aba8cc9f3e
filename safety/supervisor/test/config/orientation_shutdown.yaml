# Test rules: the defaults, with the orientation error's land stage alone
# shutting the jets down (the default action is land; the other stages and its
# hard limit are off), so the test sees one rule fire after its debounce.
rules:
  orientation_error: {enabled: true, threshold: 0.61, clear_threshold: 0.44, debounce: 0.3, hard_limit: .inf, action: jets_shutdown}
  orientation_error_warn: {enabled: false}
  orientation_error_growing: {enabled: false}
  orientation_error_persistent: {enabled: false}
