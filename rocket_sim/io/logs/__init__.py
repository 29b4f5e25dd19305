"""Flight-computer logs read into one FlightLog form."""
from rocket_sim.io.logs.flight_log import FlightLog, detect_launch
from rocket_sim.io.logs.raven import load_raven

__all__ = ["FlightLog", "detect_launch", "load_raven"]
