# Test 2 of tests/data/concealed/seiche: Hallberg's test 2 (pitch released
# from 0.03 rad, heave at zero), the seiche at another phase at the release.
source: Hallberg, Report 29, section 3 (test 2); the seiche's phase is this case's choice
pots:
  z0: 0.0
  theta0: 0.03
  eps_s: 2.0
