# Operator command to the safety supervisor. 0 is not a command, so a
# default-constructed message is rejected rather than acted on.

uint8 ARM=1
uint8 DISARM=2
uint8 EMERGENCY_STOP=3
uint8 RESET=4

std_msgs/Header header
uint8 command
# Free text for the log.
string reason
