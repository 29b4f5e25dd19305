/**:
  ros__parameters:
    forecast: ""          # empty: the embedded default forecast
    wind_model: ""        # empty: the shipped placeholder model
    site_altitude: 0.0
