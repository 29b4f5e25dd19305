/**:
  ros__parameters:
    forecast: ""          # empty: the embedded default forecast
    wind_model: ""        # empty: the shipped model (learned from the fleet)
    site_altitude: 0.0
