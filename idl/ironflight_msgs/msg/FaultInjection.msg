# A fault to inject into the plant or a component (tests and bench).

std_msgs/Header header
# What is hit, e.g. "jet/2", "imu"; and how, e.g. "flameout", "bias".
string target
string kind
# When the fault starts and how long it lasts (zero duration: until cleared).
builtin_interfaces/Time start_time
builtin_interfaces/Duration duration
# Kind-specific size (e.g. thrust loss fraction, bias in the signal's unit).
float64 magnitude
