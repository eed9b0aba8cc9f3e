# Throttle and start/stop command for the four JetCat P250 turbines.
# Jet index order everywhere in ironflight_msgs: see the JET_* constants.

uint8 NUM_JETS=4
uint8 JET_LEFT_ARM=0
uint8 JET_RIGHT_ARM=1
uint8 JET_LEFT_BACK=2
uint8 JET_RIGHT_BACK=3
# turbine_command values.
uint8 TURBINE_NO_CHANGE=0
uint8 TURBINE_START=1
uint8 TURBINE_STOP=2

std_msgs/Header header
# Throttle set point per jet [%], 0..100.
float64[4] throttle
# Per jet: TURBINE_NO_CHANGE, TURBINE_START or TURBINE_STOP.
uint8[4] turbine_command
