# Diagnostics of the flight controller, one per control step.

# qp_status values.
uint8 QP_SOLVED=0
uint8 QP_MAX_ITERATIONS=1
uint8 QP_INFEASIBLE=2
uint8 QP_NUMERICAL_ERROR=3
uint8 QP_NOT_RUN=4
# status values.
uint8 STATUS_OK=0        # this cycle's QP solved
uint8 STATUS_FALLBACK=1  # QP failed: holding the last good plan (bounded time)
uint8 STATUS_FAILED=2    # no usable plan: the supervisor must act
uint8 STATUS_WAITING=3   # active but inputs missing or stale: no command sent

std_msgs/Header header
# FlightReference.PHASE_* the controller is running.
uint8 phase
# Weight-compensation factor in use [-].
float64 alpha
uint8 qp_status
uint32 qp_iterations
# Wall time of the QP solve [s].
float64 solve_time
# True when the controller fell back to its safe law (QP failed).
bool fallback_active
# Reference minus estimate: com position (m), com velocity (m/s),
# base orientation error angle (rad).
geometry_msgs/Vector3 com_position_error
geometry_msgs/Vector3 com_velocity_error
float64 orientation_error
uint8 status
string message
# Loop timing on the node clock (flight_control::CycleTiming): a cycle
# misses its deadline when it ends more than one period after it was
# due. Never in lockstep (simulated time waits for the node); in
# wall-clock mode as on the robot.
uint32 deadline_misses      # since activation
float64 deadline_miss_ratio # [-] over the last second of cycles
float64 cycle_lateness      # [s] this cycle: end minus due time
# End-to-end latency [s] from the IMU sample behind the base estimate
# to the jet command: this cycle's (NaN when no command went out) and
# the median and 99th percentile over the last 600 commands.
float64 command_latency
float64 command_latency_median
float64 command_latency_p99
