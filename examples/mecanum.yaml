# A mecanum robot of FTC size with three dead wheels, run on the simulator by default.
# SI units: metres, radians, seconds. Frame: +x forward, +y left, heading CCW positive.
name: mecanum-example
loop_period: 0.01
backend: sim

devices:
  # Drive motors: max_velocity is the top wheel speed in rad/s (312 rpm = 32.7 rad/s).
  fl: {type: motor, max_velocity: 32.7}
  fr: {type: motor, max_velocity: 32.7, inverted: true}
  bl: {type: motor, max_velocity: 32.7}
  br: {type: motor, max_velocity: 32.7, inverted: true}
  # Dead wheels: 24 mm radius, 2000 ticks per revolution.
  odo_left: {type: encoder, ticks_per_rev: 2000, wheel_radius: 0.024}
  odo_right: {type: encoder, ticks_per_rev: 2000, wheel_radius: 0.024}
  odo_perp: {type: encoder, ticks_per_rev: 2000, wheel_radius: 0.024}
  imu: {type: imu}

drivebase:
  type: mecanum
  track_width: 0.36
  wheelbase: 0.30
  wheel_radius: 0.048
  motors: {front_left: fl, front_right: fr, back_left: bl, back_right: br}

odometry:
  type: three_wheel
  left: odo_left
  right: odo_right
  perpendicular: odo_perp
  track_width: 0.30
  perpendicular_offset: -0.10
