# The team's altimeter export: t (s from launch, whole seconds), altitude above the pad in metres.
time: {column: t, unit: s}
altitude: {column: alt, unit: m}
repeated_times: last   # three rows at t = 0 (the pad, then lift-off): the last is kept
