# A spelling the firmware took before the one table: refused, naming point_at_target.
ivpf:
  orientation: point
