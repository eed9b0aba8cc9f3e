# Reference for the flight controller, from the trajectory / phase manager.

# phase values.
uint8 PHASE_GROUNDED=0   # controller inactive, on the ground
uint8 PHASE_SPOOL_UP=1   # turbines starting / idling, alpha 0
uint8 PHASE_TAKEOFF=2    # alpha ramp 0 -> 1, CoM held
uint8 PHASE_CLIMB=3
uint8 PHASE_SQUARE=4
uint8 PHASE_HOVER=5
uint8 PHASE_DESCENT=6
uint8 PHASE_LANDING=7    # alpha ramp 1 -> 0 on the ground
uint8 PHASE_LANDED=8     # mission finished, jets may be shut down

std_msgs/Header header
# Centre of mass position (m) and velocity (m/s), world frame (header.frame_id).
geometry_msgs/Point com_position
geometry_msgs/Vector3 com_velocity
# Base (root link) orientation, world frame.
geometry_msgs/Quaternion base_orientation
# Fraction of the weight the jets must carry [-], 0 (on the ground) .. 1 (flying).
float64 alpha
uint8 phase
