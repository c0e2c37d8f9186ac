flutterlab_design: 1
source_model: flutterlab.examples.xdia (backward)
converged: true
variables:
  EI_flap: 3.2574242888907107e-09
  GJ: 9.409497375561954e-10
fields:
- card: PBAR
  id: 2
  field: I1
  initial: 3.258333333333333e-09
  value: 3.2574242888907107e-09
- card: PBAR
  id: 2
  field: J
  initial: 8.608055555555556e-10
  value: 9.409497375561954e-10
notes:
- Optimization terminated successfully
