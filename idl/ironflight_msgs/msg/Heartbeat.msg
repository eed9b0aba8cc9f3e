# Liveliness message every ironflight node publishes.

std_msgs/Header header
string node_name
# lifecycle_msgs/msg/State id of the node.
uint8 lifecycle_state_id
# Incremented by one per heartbeat ("sequence" is an IDL keyword).
uint64 sequence_number
# Inputs the node refused since it started (malformed CDR, or rejected
# by a component's checks: framework/input_checks.hpp).
uint64 rejected_inputs
