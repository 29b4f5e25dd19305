# The team's altimeter export: t(s) from launch, altitude above the pad in metres (and feet).
time: {column: "t(s)", unit: s}
altitude: {column: "alt(m)", unit: m}
