"""``python -m rocket_sim.cli``: the rocket-sim command."""
import sys

from rocket_sim.cli import main

sys.exit(main())
