# Measured state of the four turbines (ECU telemetry or the plant simulation).
# Per-jet arrays are in JetCommand.JET_* order.

# state values.
uint8 STATE_OFF=0
uint8 STATE_STARTING=1
uint8 STATE_IDLE=2
uint8 STATE_RUNNING=3
uint8 STATE_STOPPING=4
uint8 STATE_FAULT=5
# fault_code 0 means no fault; other values are ECU specific.
uint16 FAULT_NONE=0

std_msgs/Header header
uint8[4] state
# Throttle being applied [%], 0..100.
float64[4] throttle
# Shaft speed [rpm].
float64[4] rpm
# Thrust from a load cell [N]; meaningful only where thrust_measured_valid.
float64[4] thrust_measured
bool[4] thrust_measured_valid
uint16[4] fault_code
