# The RRC3 export: time (s from power-on), altitude in metres above the pad, pressure in mbar; the last
# two rows are corrupt (10700.59 m, then -2490.5 m).
time: {column: time, unit: s}
altitude: {column: altitude, unit: m}
