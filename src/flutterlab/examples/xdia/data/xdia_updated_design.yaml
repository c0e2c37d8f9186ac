flutterlab_design: 1
source_model: flutterlab.examples.xdia (backward)
converged: true
variables:
  EI_flap: 3.206419821349209e-09
  GJ: 7.80753340697599e-10
  k_bolt: 903311.2876243136
  pod_fwd: 0.01246210698650202
  pod_out: -0.039999999999999994
fields:
- card: CONM2
  id: 20008
  field: M
  initial: 0.125
  value: 0.09746210698650203
- card: CONM2
  id: 20009
  field: M
  initial: 0.125
  value: 0.177462106986502
- card: CONM2
  id: 20010
  field: M
  initial: 0.125
  value: 0.15253789301349796
- card: CONM2
  id: 20011
  field: M
  initial: 0.125
  value: 0.07253789301349799
- card: CONM2
  id: 20021
  field: M
  initial: 0.125
  value: 0.09746210698650203
- card: CONM2
  id: 20022
  field: M
  initial: 0.125
  value: 0.177462106986502
- card: CONM2
  id: 20023
  field: M
  initial: 0.125
  value: 0.15253789301349796
- card: CONM2
  id: 20024
  field: M
  initial: 0.125
  value: 0.07253789301349799
- card: PBAR
  id: 2
  field: I1
  initial: 3.258333333333333e-09
  value: 3.206419821349209e-09
- card: PBAR
  id: 2
  field: J
  initial: 8.608055555555556e-10
  value: 7.80753340697599e-10
- card: CELAS2
  id: 30001
  field: K
  initial: 500000.0
  value: 903311.2876243136
- card: CELAS2
  id: 30002
  field: K
  initial: 500000.0
  value: 903311.2876243136
- card: CELAS2
  id: 30004
  field: K
  initial: 500000.0
  value: 903311.2876243136
- card: CELAS2
  id: 30005
  field: K
  initial: 500000.0
  value: 903311.2876243136
notes:
- Optimization terminated successfully
