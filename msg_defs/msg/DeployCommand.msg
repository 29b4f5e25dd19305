# A flight computer's command to open a recovery device (flight_sim's recovery/deploy).

# header.stamp: when the flight software decided (its clock: the simulation's /clock); the simulation
# applies it at its next control tick and reports the latency.
std_msgs/Header header
# The parachute's name in the rocket description (e.g. "drogue", "main").
string device
