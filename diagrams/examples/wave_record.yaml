# A measured wave elevation driving the heave exciting force: playback of
# a recorded signal (`kind: record`) as an input of the machine.
#
#   a_z z'' = n_z z' + b_z z + F_z eta(t)
#
# with Hallberg's heave coefficients (Table 2, line a: a_z 57 kp s²/m,
# n_z -105 kp s/m, b_z -1697 kp/m) and eta the wave elevation of wave.csv
# (m; a made-up three-component wave, see the file's header) interpolated
# with a cubic spline at every RK4 stage. The record covers 0 … 25 s; a run
# longer than that is refused, not extrapolated.
#
#   seda run diagrams/examples/wave_record.yaml --plot heave.svg

name: Heave in a recorded wave
units: kp, m, s
run: {t_end: 20.0, dt: 0.001, sample: 0.01}

pots:
  a_z: {value: 57, unit: kp s²/m, description: "virtual mass in heave"}
  n_z: {value: -105, unit: kp s/m, description: "linear heave damping"}
  b_z: {value: -1697, unit: kp/m, description: "heave restoring"}
  F_z: {value: -500, unit: kp/m, description: "exciting force per metre of wave elevation"}

blocks:
  - {id: eta, kind: record, file: wave.csv, column: eta, interpolation: cubic, label: "wave probe"}
  - {id: zd, kind: integrator, input: zdd}
  - {id: z, kind: integrator, input: zd}
  - {id: Z_n, kind: pot, input: zd, pot: n_z}
  - {id: Z_b, kind: pot, input: z, pot: b_z}
  - {id: Z_F, kind: pot, input: eta, pot: F_z}
  - {id: Z_sum, kind: summer, inputs: [Z_n, Z_b, Z_F]}
  - {id: zdd, kind: pot, input: Z_sum, pot: 1/a_z}

recorder:
  - {signal: z, name: z, unit: m}
  - {signal: eta, name: eta, unit: m}
