"""Landing points and ellipses as GeoJSON and KML, from the launch site's latitude and longitude
(ENU to geodetic with pymap3d on the WGS 84 ellipsoid)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pymap3d
from numpy.typing import ArrayLike

from rocket_sim.core.rocket import LaunchSite
from rocket_sim.io.files import write_text
from rocket_sim.stochastic.statistics import ellipse_outline


def to_geodetic(east: ArrayLike, north: ArrayLike, site: LaunchSite) -> tuple[np.ndarray, np.ndarray]:
    lat, lon, _ = pymap3d.enu2geodetic(np.asarray(east), np.asarray(north), np.zeros_like(np.asarray(east, float)),
                                       site.latitude, site.longitude, site.altitude)
    return np.asarray(lat), np.asarray(lon)


def _features(layers, site):
    """Features of landing layers: dicts with name, points (n, 2) east/north m, and mean, cov (None
    for points alone)."""
    features = []
    for layer in layers:
        name = layer["name"]
        if layer.get("cov") is not None:
            for k in (1.0, 2.0):
                outline = ellipse_outline(layer["mean"], layer["cov"], k)
                lat, lon = to_geodetic(outline[:, 0], outline[:, 1], site)
                ring = [[float(a), float(b)] for a, b in zip(lon, lat)]
                features.append({"type": "Feature", "properties": {"name": f"{name}: {k:.0f} sigma landing ellipse"},
                                 "geometry": {"type": "Polygon", "coordinates": [ring]}})
        points = np.asarray(layer["points"], float).reshape(-1, 2)
        lat, lon = to_geodetic(points[:, 0], points[:, 1], site)
        features.append({"type": "Feature", "properties": {"name": f"{name}: landing points"},
                         "geometry": {"type": "MultiPoint", "coordinates": [[float(a), float(b)] for a, b in zip(lon, lat)]}})
    lat, lon = to_geodetic([0.0], [0.0], site)
    features.append({"type": "Feature", "properties": {"name": "launch site"},
                     "geometry": {"type": "Point", "coordinates": [float(lon[0]), float(lat[0])]}})
    return features


def write_geojson(path: str | Path, layers: list[dict], site: LaunchSite) -> Path:
    return write_text(path, json.dumps({"type": "FeatureCollection", "features": _features(layers, site)}))


def write_kml(path: str | Path, layers: list[dict], site: LaunchSite) -> Path:
    placemarks = []
    for feature in _features(layers, site):
        geom, name = feature["geometry"], feature["properties"]["name"]
        if geom["type"] == "Polygon":
            coords = " ".join(f"{lon:.7f},{lat:.7f},0" for lon, lat in geom["coordinates"][0])
            body = f"<Polygon><outerBoundaryIs><LinearRing><coordinates>{coords}</coordinates></LinearRing>" \
                   f"</outerBoundaryIs></Polygon>"
        elif geom["type"] == "MultiPoint":
            body = "<MultiGeometry>" + "".join(f"<Point><coordinates>{lon:.7f},{lat:.7f},0</coordinates></Point>"
                                               for lon, lat in geom["coordinates"]) + "</MultiGeometry>"
        else:
            lon, lat = geom["coordinates"]
            body = f"<Point><coordinates>{lon:.7f},{lat:.7f},0</coordinates></Point>"
        placemarks.append(f"<Placemark><name>{name}</name>{body}</Placemark>")
    text = ('<?xml version="1.0" encoding="UTF-8"?>\n<kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
            + "".join(placemarks) + "</Document></kml>\n")
    return write_text(path, text)
