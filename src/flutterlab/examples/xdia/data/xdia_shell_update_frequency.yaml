# X-DIA model updating of the SHELL level (issue 17), frequencies only: the reference document's
# first updating run as it made it (sec. 4.3.3, tables 4.8-4.10), on flutterlab's omega spar in
# CQUAD4 (XdiaParams(wing_fidelity="shell"), solid clamp):
#
#   flutterlab update src/flutterlab/examples/xdia/data/xdia_shell_update_frequency.yaml --force
#
# writes xdia_shell_updated_frequency_design.yaml next to this file: the design that
# `flutterlab xdia --wing shell --updated frequency` applies to both pod configurations.  The
# document took the model of this run for its control design and tunnel simulation (sec. 4.4:
# "the FEM model used is ... the one that arises from the 1st optimization run"); its flutter
# speed (42 m/s, sec. 4.3.3) and frequency are then predictions, and so are flutterlab's.
#
# Design variables: the document's, the three wall thicknesses of the omega spar (table 4.8:
# upper web -> bending, vertical webs and side flanges -> torsion, sec. 4.3.3), each on the
# spar's PSHELL and on its part inside the clamp's insert (the same wall), with the
# mass-preserving density law of the spar's material (sec. 4.3.3, eq. 4.5: the density moved
# from 2717 to 2697 kg/m^3; `form: exact` keeps the spar mass exactly).  Bounds: +/-25 % of
# fig. 4.2's thicknesses (3.2 / 3.6 / 3.6 mm with the fittings), wider than the document's
# moves (-13 / +18 / +18 % of the real 3.0 / 3.4 / 3.4 mm).
# Objective: eq. 4.3 (W = I) on the GVT frequencies of table 3.4 and NOTHING ELSE:
#   first bending   5.20 Hz  GVT mode 1  (model mode 5)
#   first torsion   7.43 Hz  GVT mode 2  (model mode 6, anti-symmetric torsion)
#   second torsion  7.89 Hz  GVT mode 3  (model mode 7, symmetric torsion, the flutter mode)
# The document averaged the torsions to 7.65 Hz to keep its model symmetric; flutterlab's
# symmetric model already has its torsions apart (the clamp and fuselage couple them), so the
# measured frequencies are the targets, as in the stick's xdia_update_frequency.yaml.
model: "xdia:backward:shell"
nmodes: 12
gvt: gvt_config2_backward.csv
targets:
  - {name: first_bending, gvt_mode: 1, mode: 5, weight: 1.0}
  - {name: first_torsion, gvt_mode: 2, mode: 6, weight: 1.0}
  - {name: second_torsion, gvt_mode: 3, mode: 7, weight: 1.0}
variables:
  - {name: t_upper_web, lower: 2.4e-3, upper: 4.0e-3,
     targets: [{card: PSHELL, id: 5, field: T}, {card: PSHELL, id: 15, field: T}]}
  - {name: t_vertical_webs, lower: 2.7e-3, upper: 4.5e-3,
     targets: [{card: PSHELL, id: 6, field: T}, {card: PSHELL, id: 16, field: T}]}
  - {name: t_side_flanges, lower: 2.7e-3, upper: 4.5e-3,
     targets: [{card: PSHELL, id: 7, field: T}, {card: PSHELL, id: 17, field: T}]}
laws:
  - {density: 1, form: exact}
optimizer: {method: slsqp, maxiter: 30, ftol: 1.0e-6, gradient: auto}
sensitivity: true
output:
  design: xdia_shell_updated_frequency_design.yaml
