# JetCat P250-PRO-S turbine model used by ironflight (plant, thrust UKF, MPC).
# Figures: the identified second-order kerosene model and fits published with
# iRonCub-Mk3 (ami-iit), written here as our own configuration.
#   T'' = K_T T + K_TT T^2 + K_D T' + K_DD T'^2 + K_TD T T' + c
#         + (B_U + B_T T + B_D T')(u + B_UU u^2)      T [N], u [%]
coefficients:
  K_T: 1.966616
  K_TT: -0.080328
  K_D: -0.602762
  K_DD: -0.014577
  K_TD: -0.058228
  B_U: 1.860677
  B_T: 0.007179
  B_D: -0.024865
  B_UU: 0.107362
  c: -12.044208
thrust_min: 11.08     # [N] idle
thrust_max: 227.03    # [N] usable maximum (the turbine's rating is 250 N)
throttle_max: 100.0   # [%]
# Thrust [N] from shaft speed r [kRPM]: a r^3 + b r^2 + c r + d
rpm_to_thrust: [2.7402e-04, -3.0004e-02, 1.9565, -33.116]
idle_krpm: 35.0
