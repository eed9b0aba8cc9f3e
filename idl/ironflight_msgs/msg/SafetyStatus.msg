# State of the safety supervisor, published periodically and on change.

# action values, in increasing severity (also used by SafetyEvent.action).
uint8 ACTION_NONE=0
uint8 ACTION_WARN=1
uint8 ACTION_HOLD=2
uint8 ACTION_LAND=3
uint8 ACTION_JETS_SHUTDOWN=4

std_msgs/Header header
bool armed
# Most severe action currently demanded.
uint8 action
# True while the action stays in force until a RESET command.
bool latched
# Names of the rules currently firing.
string[] fired_rules
string message
