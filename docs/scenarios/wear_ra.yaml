# Distributed wear on Ra alone: both tooth surfaces roughen from 0.8 to 12.5 um (the paper's
# set 4.1 range) over 24 s of a live run. Used by tools/wear_live.sh for the README figure.
seed: 1
events:
  - {at_s: 4, over_s: 24, ramp: {ra1: 12.5, ra2: 12.5}, label: wear}
