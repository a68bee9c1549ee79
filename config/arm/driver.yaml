# Arm driver (include/locoman/arm/arm_driver.hpp). Times in 1 kHz ticks.
comm_timeout_ticks: 5         # consecutive ticks without a reply -> communication lost
reply_length: 8               # reply DLC of the motor firmware (AK: 8, Katz: 7, old: 6)
zero_silent_ticks: 1000       # wait after set-zero (the AK firmware is silent about 1 s)
hold:                         # ArmCommand::hold: position hold where hold began
  kp_nm_per_rad: 40.0
  kd_nms_per_rad: 2.0
# Disabling sends the zero command, then exit motor mode (FD); while the FD gets
exit_attempts: 3              # no reply, the pair goes out again: this many times in all
fault:  # sent every tick in fault: damping only, a loaded arm sinks instead of falling freely
  # (8 kg at 0.35 m horizontal is 27 N m: at kd = 5, the top of the AK range, it sinks at most 5.5 rad/s)
  damping_kd_nms_per_rad: 5.0
