# Real flights with their teams' published rocket data, logs and GNSS tracks (RocketPy's notebooks and
# data, MIT licence: LICENSE-RocketPy-MIT.txt; NDRT 2020 as in ../flights/ndrt_2020). Paths are
# relative to this file. `rocket-sim validate --fleet` flies each and compares it with its records. Logs are
# read in the format recognised from their content (rocket-sim logs identify); Astra's and Erebus's state no
# unit, so their maps say metres.
flights:
  - name: ndrt_2020
    rocket: ../rockets/ndrt_2020.yaml
    log: {file: ../flights/ndrt_2020/raven_flight_data.csv}
  - name: juno3
    rocket: juno3/juno3.yaml
    log: {file: juno3/cots_altimeter.csv}
    gnss: juno3/cots_GNSS.csv
  - name: halcyon
    rocket: halcyon/halcyon.yaml
    log: {file: halcyon/altimeter_halcyon_10hz.csv}
    gnss: halcyon/gnss_halcyon.csv
  - name: andromeda
    rocket: andromeda/andromeda.yaml
    log: {file: andromeda/flight_data.csv}
  - name: astra
    rocket: astra/astra.yaml
    log: {file: astra/flight_data.csv, columns: astra/log_columns.yaml}
    gnss: astra/flight_data.csv
  - name: erebus
    rocket: erebus/erebus.yaml
    log: {file: erebus/flight_data_filtered.csv, columns: erebus/log_columns.yaml}
  - name: hedy_2025
    rocket: hedy/hedy.yaml
    log: {file: hedy/filtered_data_10hz.csv}
    gnss: hedy/gnssInfo.csv
