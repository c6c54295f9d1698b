"""POV-Ray's patterns: functions from points in pattern space to values in [0, 1]."""
