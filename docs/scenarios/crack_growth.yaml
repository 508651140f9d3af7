# A root crack on tooth 5 of gear 1 at the default physical gearbox (configure_by physical:
# 3187.5 rpm, 3800 N m, the casing accelerometer at 51.2 kHz): 30 s healthy (the indicators'
# baseline is the first 20 s), then the crack appears at 2 % of the tooth's stiffness and
# grows linearly to 50 % over 60 s. Used by the README's indicator trend and detection
# figures (tools/indicators_demo.sh).
seed: 1
initial: {configure_by: physical}
events:
  - {at_s: 30, set: {crack1_tooth: 5, crack1_severity: 0.02}, label: crack onset}
  - {at_s: 30, over_s: 60, ramp: {crack1_severity: 0.5}, label: crack growth}
