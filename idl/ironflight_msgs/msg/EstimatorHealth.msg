# Health of a state estimator (base, thrust, ...).

# status values.
uint8 STATUS_OK=0
uint8 STATUS_INITIALIZING=1
uint8 STATUS_DEGRADED=2
uint8 STATUS_DIVERGED=3
uint8 STATUS_FAILED=4

std_msgs/Header header
# Which estimator, e.g. "base", "thrust".
string estimator
uint8 status
string message
