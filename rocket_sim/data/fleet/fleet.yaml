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
  - name: hedy_2025
    rocket: hedy/hedy.yaml
    log: {file: hedy/filtered_altitude_10hz.csv, columns: hedy/log_columns.yaml}
    gnss: hedy/gnssInfo.csv
