"""Files in and out: rocket descriptions, motors, atmosphere profiles, results."""
