# Test 2 of tests/data/concealed/carriage_vibration: Hallberg's test 2 (pitch
# released from 0.03 rad, heave at zero), the carriage ringing at another phase.
source: Hallberg, Report 29, section 3 (test 2); the vibration's phase is this case's choice
pots:
  z0: 0.0
  theta0: 0.03
  phi_v: 1.0
