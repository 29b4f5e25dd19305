# A flight computer's answer to a control tick (sil/ack): in lockstep the simulation advances only when
# the tick it published has been answered.

# header.stamp: the tick answered (its LoopTick's stamp).
std_msgs/Header header
uint64 step
# Commands (recovery/deploy and air_brakes/command) the flight computer has sent in all, this tick's
# included: the simulation waits until it has received as many before it advances.
uint64 commands
