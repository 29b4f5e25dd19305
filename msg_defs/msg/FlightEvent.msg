# A flight event with the time and position at which it happened.
uint8 LAUNCH = 0
uint8 TOWER_CLEAR = 1
uint8 BURNOUT = 2
uint8 APOGEE = 3
uint8 SEPARATION = 4
uint8 DROGUE = 5
uint8 MAIN = 6
uint8 PARACHUTE_FAILURE = 7
uint8 LANDED = 8
uint8 OTHER = 255

# header.stamp: simulation time of the event; header.frame_id: map (ENU).
std_msgs/Header header
uint8 kind
# The event's name as the simulator calls it (e.g. "drogue", "main_trigger").
string name
# The body it happened to: "rocket", or "upper"/"booster" after a staging.
string body
geometry_msgs/Point position
geometry_msgs/Vector3 velocity
