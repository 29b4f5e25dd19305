"""Flight scenarios built from the core's rocket and parachute models (the paper's Section 2)."""
