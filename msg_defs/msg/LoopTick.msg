# flight_sim in the loop: one control tick's sensor readings are out (sil/tick).

# header.stamp: the simulation time of the tick (also on /clock); every reading of this tick carries it.
std_msgs/Header header
uint64 step
# The topics that carry a reading stamped with this tick (a sensor samples at its own rate), so that a
# flight computer knows when it has all of them whatever order they arrive in.
string[] topics
