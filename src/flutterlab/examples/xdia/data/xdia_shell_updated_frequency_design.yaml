flutterlab_design: 1
source_model: flutterlab.examples.xdia (backward)
converged: true
variables:
  t_upper_web: 0.0027590379603318863
  t_vertical_webs: 0.0045
  t_side_flanges: 0.0027
fields:
- card: PSHELL
  id: 5
  field: T
  initial: 0.0032
  value: 0.0027590379603318863
- card: PSHELL
  id: 15
  field: T
  initial: 0.0032
  value: 0.0027590379603318863
- card: PSHELL
  id: 6
  field: T
  initial: 0.0036000000000000003
  value: 0.0045
- card: PSHELL
  id: 16
  field: T
  initial: 0.0036000000000000003
  value: 0.0045
- card: PSHELL
  id: 7
  field: T
  initial: 0.0036000000000000003
  value: 0.0027
- card: PSHELL
  id: 17
  field: T
  initial: 0.0036000000000000003
  value: 0.0027
- card: MAT1
  id: 1
  field: RHO
  initial: 2717.0
  value: 2628.8851441262755
notes:
- Optimization terminated successfully
