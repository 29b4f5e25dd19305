# A flight computer's command to its air brakes (flight_sim's air_brakes/command).

# header.stamp: when the flight software decided.
std_msgs/Header header
# The commanded drag device's name; empty: the description's only one.
string device
# Deployment fraction commanded, 0 (closed) to 1 (fully open); the actuator follows after its latency
# at its rate limit.
float64 fraction
