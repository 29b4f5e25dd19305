# A flight computer's barometric altitude, stamped with the time it was measured. (std_msgs/Float64
# has no stamp: a subscriber to several topics cannot put it in time order with the others; MAVROS's
# mavros_msgs/Altitude is stamped for the same reason.)

# header.stamp: when the barometer was read; header.frame_id: the flight computer's.
std_msgs/Header header
# m above the launch pad, as the flight computer reports it.
float64 altitude
