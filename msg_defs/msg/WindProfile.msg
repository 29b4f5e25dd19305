# An atmosphere profile: wind (and optionally temperature and pressure) against altitude.
# header.frame_id is the ENU frame the wind components refer to (map).
std_msgs/Header header
# Altitude above mean sea level, m, increasing.
float64[] altitude
# Wind: the air's velocity (where it blows to), m/s.
float64[] east
float64[] north
float64[] up
# Optional: empty when unknown. K and Pa.
float64[] temperature
float64[] pressure
# Where it comes from (file, forecast, "sample <seed> <index>").
string source
