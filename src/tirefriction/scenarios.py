"""The scenarios' constants: the tires, cars and brake inputs of the systems, examples and benchmarks.

Plain numbers, imported by every layer (the declarations take their defaults from here)."""

# The stiff, high-grip tire of the benchmark scenarios (besides the defaults)
STIFF_TIRE = {"sigma0": 181.54, "sigma1": 0.7, "mu_c": 0.8, "mu_s": 1.55, "v_s": 6.57}

WHEEL_RADIUS = 0.3  # [m] the effective tire radius of every wheel

# The quarter car of the one-wheel braking systems, at 20 m/s
V0_ONE_WHEEL = 20.0

# The vehicle of the braking systems: a mid-size car at 100 km/h
V0_VEHICLE = 100.0 / 3.6
OMEGA0_VEHICLE = V0_VEHICLE / WHEEL_RADIUS

# The emergency stop of the vehicle systems: a pedal torque of T_PEDAL [N*m] over the four brakes,
# 70 % front and 30 % rear, ramped in over BRAKE_RAMP [s]
T_PEDAL = 8000.0
FRONT_SHARE = 0.7
BRAKE_RAMP = 0.2
VEHICLE_STOP_TIME = 5.0
