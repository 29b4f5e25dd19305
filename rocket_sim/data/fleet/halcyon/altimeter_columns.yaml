# The team's flight computer, filtered: ts (s from launch), altitude above the ground in metres.
time: {column: ts, unit: s}
altitude: {column: filtered_altitude_AGL, unit: m}
