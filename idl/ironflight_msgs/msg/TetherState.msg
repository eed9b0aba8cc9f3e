# Safety tether (crane line) measurement.

std_msgs/Header header
float64 tension  # [N]
float64 length   # paid-out length [m]
bool taut
