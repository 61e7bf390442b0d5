# The hidden truth of tests/data/concealed/end_stop (out of vocabulary): a
# rubber buffer under the heave rod's travel, touched when the model sinks
# below z = −z_s, z_s = 10 mm: a one-sided spring F = k_s max(−z_s − z, 0),
# k_s = 1500 kp/m (about the hydrostatic stiffness), written with
# max(a, 0) = (a + |a|)/2. In test 1 (released from z = 0.03 m) only the first
# trough reaches the buffer, for about a quarter of a second; in test 2 the
# heave never does. A force that acts only beyond a threshold, in one
# record, for one swing is no term of the library: every entry acts at
# every amplitude and in every record.
#
# Hallberg's simplified equation (Report 29, eq. 10, 11, 33), as in
# diagrams/hallberg_simplified.yaml; the hidden term's blocks are marked
# HIDDEN. Test 1: z = 0.03 m, θ = 0 at rest; test 2: `--pots diagrams/pots/test2.yaml`.

name: Hallberg simplified with a soft end stop of the heave rig (hidden truth, out of vocabulary)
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
  z_s: {value: 0.010, unit: m,    description: "HIDDEN: depth of the end stop below the equilibrium"}
  k_s: {value: 1500,  unit: kp/m, description: "HIDDEN: stiffness of the rubber buffer"}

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
  - {id: es_c,  kind: constant, value: z_s, label: "HIDDEN z_s"}
  - {id: es_a,  kind: summer, inputs: [-z, -es_c], label: "HIDDEN a = −z_s − z"}
  - {id: es_ab, kind: function, fn: abs, input: es_a, label: "HIDDEN |a|"}
  - {id: es_s,  kind: summer, inputs: [es_a, es_ab], label: "HIDDEN a + |a| = 2 max(a, 0)"}
  - {id: Z_es,  kind: pot, input: es_s, pot: k_s/2, label: "HIDDEN end-stop force"}
  - {id: Z_sum, kind: summer, inputs: [Z_n, Z_b, Z_p, Z_F, Z_es]}
  - {id: zdd,  kind: pot, input: Z_sum, pot: 1/a_z}

  - {id: T_n,  kind: pot, input: thetad, pot: n_t}
  - {id: T_b,  kind: pot, input: theta,  pot: b_t}
  - {id: T_p,  kind: pot, input: z,      pot: p_t}
  - {id: T_F,  kind: pot, input: sin_t,  pot: F_t}
  - {id: T_sum, kind: summer, inputs: [T_n, T_b, T_p, T_F]}
  - {id: thetadd, kind: pot, input: T_sum, pot: 1/a_t}

recorder:
  - {signal: z,     name: z,     unit: m}
  - {signal: theta, name: theta, unit: rad}
