# The team's altimeter export, filtered: altitude above the pad in metres, t (s from launch).
time: {column: t, unit: s}
altitude: {column: alt, unit: m}
