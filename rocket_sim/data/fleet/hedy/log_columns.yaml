# The CATS computer's filtered altitude (filteredDataInfo.csv, decimated here from 100 Hz to every tenth
# row): ts (s from launch), height above the ground in metres.
time: {column: ts, unit: s}
altitude: {column: filteredAltitudeAGL, unit: m}
