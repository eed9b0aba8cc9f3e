# One rule firing in the safety supervisor (published once per firing).

std_msgs/Header header
# Name of the rule that fired.
string rule
# Observed value and the threshold it crossed, in the rule's unit.
float64 value
float64 threshold
# SafetyStatus.ACTION_* taken.
uint8 action
