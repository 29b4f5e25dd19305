# Real flights with their teams' published rocket data, logs and GNSS tracks (RocketPy's notebooks and
# data, MIT licence: LICENSE-RocketPy-MIT.txt; NDRT 2020 as in ../flights/ndrt_2020). Paths are
# relative to this file. `rocket-sim validate --fleet` flies each and compares it with its records.
flights:
  - name: ndrt_2020
    rocket: ../rockets/ndrt_2020.yaml
    log: {file: ../flights/ndrt_2020/raven_flight_data.csv, kind: raven}
  - name: juno3
    rocket: juno3/juno3.yaml
    log: {file: juno3/cots_altimeter.csv, columns: juno3/altimeter_columns.yaml}
    gnss: juno3/cots_GNSS.csv
  - name: halcyon
    rocket: halcyon/halcyon.yaml
    log: {file: halcyon/altimeter_halcyon_10hz.csv, columns: halcyon/altimeter_columns.yaml}
    gnss: halcyon/gnss_halcyon.csv
  - name: andromeda
    rocket: andromeda/andromeda.yaml
    log: {file: andromeda/flight_data.csv, columns: andromeda/log_columns.yaml}
  - name: astra
    rocket: astra/astra.yaml
    log: {file: astra/flight_data.csv, columns: astra/log_columns.yaml}
    gnss: astra/flight_data.csv
  - name: erebus
    rocket: erebus/erebus.yaml
    log: {file: erebus/flight_data_filtered.csv, columns: erebus/log_columns.yaml}
  # Hedy's liquid motor (three tanks draining at their own rates) is not yet a form the description has:
  # its track measures the wind, but it is not flown. Launch as its notebook gives it: 2025-10-12 17:00
  # Europe/Lisbon (16:00 UTC); the notebook asks Open-Elevation for the height, the other EuRoC notebooks
  # give 160 m for the same range.
  - name: hedy_2025
    launch:
      site: {latitude: 39.39046096801758, longitude: -8.288534164428711, altitude: 160.0}
      time: 2025-10-12T16:00:00Z
      weather: weather/hedy_euroc_2025_weather_data.nc
    log: {file: hedy/filtered_altitude_10hz.csv, columns: hedy/log_columns.yaml}
    gnss: hedy/gnssInfo.csv
