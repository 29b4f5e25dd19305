"""Rocket geometry to the paper's parameter tables: normal force and centre of pressure (Barrowman),
axial force, roll and mass properties from components. numpy only: part of the physics core."""
