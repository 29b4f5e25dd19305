# Landing statistics of a Monte Carlo batch; positions in m east and north of the launch pad (map, ENU).
std_msgs/Header header
uint32 n
uint32 n_failed
uint32 n_parachute_failures
uint32 seed
string scenario
float64 mean_east
float64 mean_north
# Row-major 2x2 covariance of (east, north), m^2.
float64[4] covariance
Ellipse ellipse_1sigma
Ellipse ellipse_2sigma
float64 apogee_mean
float64 apogee_std
# The launch site the positions are relative to.
float64 site_latitude
float64 site_longitude
float64 site_altitude
