"""A flown flight to a rosbag2 MCAP bag without DDS: the topics flight_sim publishes, at its rate."""
from rocket_sim.flight.telemetry import sample
from rocket_sim.io.bag import BagWriter
from rocket_sim.ros.messages import TOPICS, absolute, event_message, geodetic, telemetry_messages

FRAMES = ("map", "base_link", "base_link")


def export_bag(result, site, directory, rate_hz=100.0, frames=FRAMES):
    """Write ``result``'s main body as a bag in ``directory``; returns the directory."""
    events = sorted(result.bodies[result.main].events, key=lambda e: e.t)
    samples = list(sample(result, rate_hz))
    fixes = zip(*geodetic([s.position for s in samples], site))
    with BagWriter(directory) as bag:
        k = 0
        for s, fix in zip(samples, fixes):
            while k < len(events) and events[k].t <= s.t:
                bag.write(absolute(TOPICS["events"]), event_message(events[k], frames[0]), events[k].t * 1e9)
                k += 1
            for key, msg in telemetry_messages(s, fix, frames).items():
                bag.write(absolute(TOPICS[key]), msg, s.t * 1e9)
        for event in events[k:]:
            bag.write(absolute(TOPICS["events"]), event_message(event, frames[0]), event.t * 1e9)
    return directory
