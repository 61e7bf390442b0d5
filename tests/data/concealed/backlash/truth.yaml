# The hidden truth of tests/data/concealed/backlash (out of vocabulary): play
# in the linkage of the heave transducer (the rack and pinion of a
# potentiometer, a slack wire over a pulley). The recorded heave y stands
# still while the motion z crosses a dead band of ±δ, δ = 0.5 mm, and then
# follows it through a stiff but compliant linkage: y' = k dz(z − y), with the
# dead zone dz(e) = e − clip(e, −δ, δ), clip(e) = (|e + δ| − |e − δ|)/2, and
# k = 500 1/s. Once the play is taken up, y ≈ z − δ sign(z'): a step of 2δ at
# every reversal of the motion, whatever its amplitude. The recorded value
# is hysteretic — it depends on the direction of the last motion — which no
# sensor entry of the library (offset, gain, drift, lag, time shift) is.
#
# Hallberg's simplified equation (Report 29, eq. 10, 11, 33), as in
# diagrams/hallberg_simplified.yaml; the hidden term's blocks are marked
# HIDDEN. Test 1: z = 0.03 m, θ = 0 at rest; test 2: `--pots diagrams/pots/test2.yaml`.

name: Hallberg simplified with play (backlash) in the heave transducer (hidden truth, out of vocabulary)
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
  delta_z: {value: 5.0e-4, unit: m,   description: "HIDDEN: half-width of the play in the heave transducer"}
  kb_z:    {value: 500,    unit: 1/s, description: "HIDDEN: stiffness of the linkage once the play is taken up"}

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
  - {id: bl_e,  kind: summer, inputs: [z, -bl_y], label: "HIDDEN e = z − y"}
  - {id: bl_d,  kind: constant, value: delta_z, label: "HIDDEN δ"}
  - {id: bl_ep, kind: summer, inputs: [bl_e, bl_d], label: "HIDDEN e + δ"}
  - {id: bl_em, kind: summer, inputs: [bl_e, -bl_d], label: "HIDDEN e − δ"}
  - {id: bl_ap, kind: function, fn: abs, input: bl_ep, label: "HIDDEN |e + δ|"}
  - {id: bl_am, kind: function, fn: abs, input: bl_em, label: "HIDDEN |e − δ|"}
  - {id: bl_cs, kind: summer, inputs: [bl_ap, -bl_am], label: "HIDDEN 2 clip(e)"}
  - {id: bl_c,  kind: pot, input: bl_cs, pot: 0.5, label: "HIDDEN clip(e)"}
  - {id: bl_dz, kind: summer, inputs: [bl_e, -bl_c], label: "HIDDEN dead zone dz(e)"}
  - {id: bl_k,  kind: pot, input: bl_dz, pot: kb_z, label: "HIDDEN k dz(e)"}
  - {id: bl_y,  kind: integrator, input: bl_k, initial: z0, label: "HIDDEN recorded heave y"}
  - {id: Z_sum, kind: summer, inputs: [Z_n, Z_b, Z_p, Z_F]}
  - {id: zdd,  kind: pot, input: Z_sum, pot: 1/a_z}

  - {id: T_n,  kind: pot, input: thetad, pot: n_t}
  - {id: T_b,  kind: pot, input: theta,  pot: b_t}
  - {id: T_p,  kind: pot, input: z,      pot: p_t}
  - {id: T_F,  kind: pot, input: sin_t,  pot: F_t}
  - {id: T_sum, kind: summer, inputs: [T_n, T_b, T_p, T_F]}
  - {id: thetadd, kind: pot, input: T_sum, pot: 1/a_t}

recorder:
  - {signal: bl_y, name: z, unit: m}
  - {signal: theta, name: theta, unit: rad}
