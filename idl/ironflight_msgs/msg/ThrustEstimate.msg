# Per-jet thrust estimate from the thrust estimator (a UKF over the jet model).
# Per-jet arrays are in JetCommand.JET_* order.

# health values.
uint8 HEALTH_OK=0
uint8 HEALTH_DEGRADED=1
uint8 HEALTH_FAILED=2

std_msgs/Header header
float64[4] thrust                # [N]
float64[4] thrust_rate           # [N/s]
float64[4] thrust_variance       # [N^2]
float64[4] thrust_rate_variance  # [(N/s)^2]
# Delivered / core thrust (1 = healthy; lower after a thrust loss with the
# shaft at speed). thrust is already the delivered thrust.
float64[4] efficiency            # [-]
uint8[4] health
