flutterlab_design: 1
source_model: flutterlab.examples.xdia (backward)
converged: true
variables:
  t_upper_web: 0.003289356638809608
  t_vertical_webs: 0.00396926543426664
  t_side_flanges: 0.0032358966380822353
fields:
- card: PSHELL
  id: 5
  field: T
  initial: 0.0032
  value: 0.003289356638809608
- card: PSHELL
  id: 15
  field: T
  initial: 0.0032
  value: 0.003289356638809608
- card: PSHELL
  id: 6
  field: T
  initial: 0.0036000000000000003
  value: 0.00396926543426664
- card: PSHELL
  id: 16
  field: T
  initial: 0.0036000000000000003
  value: 0.00396926543426664
- card: PSHELL
  id: 7
  field: T
  initial: 0.0036000000000000003
  value: 0.0032358966380822353
- card: PSHELL
  id: 17
  field: T
  initial: 0.0036000000000000003
  value: 0.0032358966380822353
- card: MAT1
  id: 1
  field: RHO
  initial: 2717.0
  value: 2634.0409546302362
notes:
- Optimization terminated successfully
