# A limiter and a lookup table, as an analog programmer sets them up:
# a mooring line that goes slack (table: no force below zero extension,
# stiffening above) and a fender whose force saturates (limiter), on a
# body of unit mass released from x0:
#
#   x'' = n x' + table(x) + limit(-k x, -F, F)
#
#   seda run diagrams/examples/saturating_spring.yaml --plot spring.svg

name: Slack mooring and saturating fender
units: SI (per unit mass)
run: {t_end: 20.0, dt: 0.001, sample: 0.01}

pots:
  n: {value: -0.1, unit: N s/m, description: "linear damping"}
  k: {value: 9, unit: N/m, description: "fender stiffness"}
  F: {value: 0.6, unit: N, description: "fender force at which it saturates"}
  x0: {value: 0.5, unit: m, description: "release"}

blocks:
  - {id: xd, kind: integrator, input: xdd}
  - {id: x, kind: integrator, input: xd, initial: x0}
  - {id: X_n, kind: pot, input: xd, pot: n}
  - {id: line, kind: table, input: x, interpolation: linear,
     points: [[-1, 0], [0, 0], [0.2, -0.4], [0.4, -1.2], [1, -4.8]],
     label: "mooring line: slack below 0"}
  - {id: kx, kind: pot, input: x, pot: k}
  - {id: fender, kind: limiter, input: -kx, min: "-F", max: F}
  - {id: xdd, kind: summer, inputs: [X_n, line, fender]}

recorder:
  - {signal: x, name: x, unit: m}
  - {signal: line, name: line, unit: N}
  - {signal: fender, name: fender, unit: N}
