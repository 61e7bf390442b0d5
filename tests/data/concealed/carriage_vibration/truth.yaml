# The hidden truth of tests/data/concealed/carriage_vibration (out of
# vocabulary): the heave transducer is fixed to the carriage, and the
# carriage (the beam the heave rod hangs from) rings at its first vertical
# bending mode, ω_v = 25 rad/s (3.98 Hz, period 0.25 s), set off by the
# release; it dies out with a time constant T_v = 1.5 s (ζ = 0.027). The
# recorded heave is the motion plus A_v e^(−t/T_v) sin(ω_v t + φ_v),
# A_v = 0.4 mm: a decaying line far above the modes (5.1, 6.3 rad/s) and
# their harmonics, strongest in the first seconds. No entry of the library
# records a vibration of its own.
#
# Hallberg's simplified equation (Report 29, eq. 10, 11, 33), as in
# diagrams/hallberg_simplified.yaml; the hidden term's blocks are marked
# HIDDEN. Test 1: z = 0.03 m, θ = 0 at rest; test 2: `--pots tests/data/concealed/carriage_vibration/test2.yaml`.

name: Hallberg simplified with the carriage ringing in the heave record (hidden truth, out of vocabulary)
units: kp, m, s, rad
run: {t_end: 6.0, dt: 0.001, sample: 0.005}

pots:
  a_z:   {value: 57, min: 0,    unit: kp s²/m,  description: "virtual mass in heave (eq. 11)"}
  n_z:   {value: -105, max: 0,  unit: kp s/m,   description: "linear heave damping (eq. 11)"}
  b_z:   {value: -1697, unit: kp/m,     description: "heave restoring, -γ A_wp (eq. 33)"}
  p_z:   {value: -151,  unit: kp/rad,   description: "hydrostatic coupling, pitch in heave (eq. 33)"}
  F_z:   {value: 0,     unit: kp,       description: "exciting force amplitude, F_z cos(ωt + ε_z) (eq. 16)"}
  eps_z: {value: 0,     unit: rad,      description: "phase of the exciting force"}
  a_t:   {value: 50, min: 0,    unit: kp m s²,  description: "virtual moment of inertia in pitch (eq. 11)"}
  n_t:   {value: -75, max: 0,   unit: kp m s,   description: "linear pitch damping (eq. 11)"}
  b_t:   {value: -1524, unit: kp m/rad, description: "pitch restoring (eq. 33)"}
  p_t:   {value: -151,  unit: kp,       description: "hydrostatic coupling, heave in pitch (eq. 33)"}
  F_t:   {value: 0,     unit: kp m,     description: "exciting moment amplitude, F_t sin(ωt + ε_t) (eq. 16)"}
  eps_t: {value: 0,     unit: rad,      description: "phase of the exciting moment"}
  omega: {value: 5.4,   unit: rad/s,    description: "wave frequency"}
  z0:     {value: 0.03, unit: m,   description: "initial heave"}
  theta0: {value: 0.0,  unit: rad, description: "initial pitch"}
  A_v:   {value: 4.0e-4, unit: m,     description: "HIDDEN: amplitude of the carriage vibration in the heave record"}
  w_v:   {value: 25,     unit: rad/s, description: "HIDDEN: the carriage mode"}
  T_v:   {value: 1.5,    unit: s,     description: "HIDDEN: time constant of its decay"}
  phi_v: {value: 0.0,    unit: rad,   description: "HIDDEN: its phase at the release"}

blocks:
  - {id: zd,     kind: integrator, input: zdd}
  - {id: z,      kind: integrator, input: zd, initial: z0, max: 0.05}
  - {id: thetad, kind: integrator, input: thetadd}
  - {id: theta,  kind: integrator, input: thetad, initial: theta0, max: 0.05}

  - {id: time,   kind: time}
  - {id: wt,     kind: pot, input: time, pot: omega}
  - {id: eps_zc, kind: constant, value: eps_z}
  - {id: eps_tc, kind: constant, value: eps_t}
  - {id: ph_z,   kind: summer, inputs: [wt, eps_zc]}
  - {id: ph_t,   kind: summer, inputs: [wt, eps_tc]}
  - {id: cos_z,  kind: function, fn: cos, input: ph_z}
  - {id: sin_t,  kind: function, fn: sin, input: ph_t}

  - {id: Z_n,  kind: pot, input: zd,    pot: n_z}
  - {id: Z_b,  kind: pot, input: z,     pot: b_z}
  - {id: Z_p,  kind: pot, input: theta, pot: p_z}
  - {id: Z_F,  kind: pot, input: cos_z, pot: F_z}
  - {id: cv_w,  kind: pot, input: time, pot: w_v, label: "HIDDEN ω_v t"}
  - {id: cv_pc, kind: constant, value: phi_v, label: "HIDDEN φ_v"}
  - {id: cv_ph, kind: summer, inputs: [cv_w, cv_pc], label: "HIDDEN ω_v t + φ_v"}
  - {id: cv_s,  kind: function, fn: sin, input: cv_ph, label: "HIDDEN sin(ω_v t + φ_v)"}
  - {id: cv_d,  kind: pot, input: time, pot: 1/T_v, label: "HIDDEN t/T_v"}
  - {id: cv_e,  kind: function, fn: exp, input: -cv_d, label: "HIDDEN e^(−t/T_v)"}
  - {id: cv_m,  kind: multiplier, inputs: [cv_s, cv_e], label: "HIDDEN the decaying ring"}
  - {id: cv_a,  kind: pot, input: cv_m, pot: A_v, label: "HIDDEN the vibration in the record"}
  - {id: cv_r,  kind: summer, inputs: [z, cv_a], label: "HIDDEN recorded heave"}
  - {id: Z_sum, kind: summer, inputs: [Z_n, Z_b, Z_p, Z_F]}
  - {id: zdd,  kind: pot, input: Z_sum, pot: 1/a_z}

  - {id: T_n,  kind: pot, input: thetad, pot: n_t}
  - {id: T_b,  kind: pot, input: theta,  pot: b_t}
  - {id: T_p,  kind: pot, input: z,      pot: p_t}
  - {id: T_F,  kind: pot, input: sin_t,  pot: F_t}
  - {id: T_sum, kind: summer, inputs: [T_n, T_b, T_p, T_F]}
  - {id: thetadd, kind: pot, input: T_sum, pot: 1/a_t}

recorder:
  - {signal: cv_r, name: z, unit: m}
  - {signal: theta, name: theta, unit: rad}
