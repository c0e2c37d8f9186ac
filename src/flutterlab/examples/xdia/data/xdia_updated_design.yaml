flutterlab_design: 1
source_model: flutterlab.examples.xdia (backward)
converged: true
variables:
  EI_flap: 3.209643913232382e-09
  GJ: 7.79938030584805e-10
  k_bolt: 884629.4106581574
  pod_fwd: 0.012043755510909025
  pod_out: -0.04
fields:
- card: CONM2
  id: 20008
  field: M
  initial: 0.125
  value: 0.09704375551090902
- card: CONM2
  id: 20009
  field: M
  initial: 0.125
  value: 0.17704375551090903
- card: CONM2
  id: 20010
  field: M
  initial: 0.125
  value: 0.15295624448909098
- card: CONM2
  id: 20011
  field: M
  initial: 0.125
  value: 0.07295624448909097
- card: CONM2
  id: 20021
  field: M
  initial: 0.125
  value: 0.09704375551090902
- card: CONM2
  id: 20022
  field: M
  initial: 0.125
  value: 0.17704375551090903
- card: CONM2
  id: 20023
  field: M
  initial: 0.125
  value: 0.15295624448909098
- card: CONM2
  id: 20024
  field: M
  initial: 0.125
  value: 0.07295624448909097
- card: PBAR
  id: 2
  field: I1
  initial: 3.258333333333333e-09
  value: 3.209643913232382e-09
- card: PBAR
  id: 2
  field: J
  initial: 8.608055555555556e-10
  value: 7.79938030584805e-10
- card: CELAS2
  id: 30001
  field: K
  initial: 500000.0
  value: 884629.4106581574
- card: CELAS2
  id: 30002
  field: K
  initial: 500000.0
  value: 884629.4106581574
- card: CELAS2
  id: 30004
  field: K
  initial: 500000.0
  value: 884629.4106581574
- card: CELAS2
  id: 30005
  field: K
  initial: 500000.0
  value: 884629.4106581574
notes:
- Optimization terminated successfully
