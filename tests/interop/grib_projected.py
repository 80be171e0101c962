"""ecCodes' side of tests/grib_projected.rs.

make SRC DIR: from NCEP's NAM file (Lambert conformal, 93 x 65), writes into
DIR the same fields (gh, t, r, u, v on pressure levels, surface pressure and
orography) with their values unchanged on other grid definitions, which
ecCodes encodes: nam-polar.grib2 (polar stereographic, template 3.20),
nam-mercator.grib2 (3.10), nam-rotated.grib2 (rotated lat/lon, 3.1),
nam-gaussian.grib2 (regular Gaussian N32, 3.40, the first 64 rows),
reduced-gg.grib2 (gh, t, r, u, v at 500 and 700 hPa on ecCodes' reduced
Gaussian sample, rows of different lengths), and
nam-integer.grib2 (the NAM grid, code table 5.1 = 1, integer original
values). u and v stay relative to the grid where the flags say so.

points FILE LEVEL...: for 20 named places, the grid point ecCodes finds
nearest, its latitude/longitude from ecCodes, and gh, t, r there on each
level, with u and v turned east/north by an angle computed here from the
grid's own parameters (LoV and the cone constant, or the rotated pole), as
JSON on stdout.

recompute FILE GRID_JSON ALTITUDE: icing, DoR and risk of every cell of a
planning grid (`wxplan grid --json`) on a Lambert conformal file, from
ecCodes' values and this script's own sampling, as JSON on stdout.
"""

import json
import math
import sys

import eccodes as ec

PLACES = [
    ("Denver", 39.74, -104.99),
    ("Chicago", 41.88, -87.63),
    ("New York", 40.71, -74.01),
    ("Los Angeles", 34.05, -118.24),
    ("Seattle", 47.61, -122.33),
    ("Miami", 25.76, -80.19),
    ("Houston", 29.76, -95.37),
    ("Minneapolis", 44.98, -93.27),
    ("Salt Lake City", 40.76, -111.89),
    ("Phoenix", 33.45, -112.07),
    ("Atlanta", 33.75, -84.39),
    ("Boston", 42.36, -71.06),
    ("Kansas City", 39.10, -94.58),
    ("Calgary", 51.05, -114.07),
    ("Winnipeg", 49.90, -97.14),
    ("Toronto", 43.65, -79.38),
    ("Monterrey", 25.69, -100.32),
    ("Boise", 43.62, -116.21),
    ("Memphis", 35.15, -90.05),
    ("Bismarck", 46.81, -100.78),
]

NEEDED = {"gh", "t", "r", "u", "v"}


def fields(path):
    ec.codes_grib_multi_support_on()
    with open(path, "rb") as f:
        while True:
            h = ec.codes_grib_new_from_file(f)
            if h is None:
                return
            yield h


def wanted(h):
    sn = ec.codes_get(h, "shortName")
    lt = ec.codes_get(h, "typeOfLevel")
    return (sn in NEEDED and lt == "isobaricInhPa") or (sn in ("sp", "orog") and lt == "surface")


def regrid(h, kind):
    """Puts the field's values, unchanged, on another grid definition."""
    vals = ec.codes_get_values(h)
    nx, ny = ec.codes_get(h, "Nx"), ec.codes_get(h, "Ny")
    if kind == "integer":
        # After the values: packing them again resets the key to 0.
        ec.codes_set_values(h, vals)
        ec.codes_set(h, "typeOfOriginalFieldValues", 1)
        assert ec.codes_get(h, "typeOfOriginalFieldValues") == 1
        return
    if kind == "polar":
        ec.codes_set(h, "gridDefinitionTemplateNumber", 20)
        ec.codes_set(h, "shapeOfTheEarth", 6)
        ec.codes_set(h, "Nx", nx)
        ec.codes_set(h, "Ny", ny)
        ec.codes_set(h, "latitudeOfFirstGridPointInDegrees", 15.0)
        ec.codes_set(h, "longitudeOfFirstGridPointInDegrees", 225.0)
        ec.codes_set(h, "LaDInDegrees", 60.0)
        ec.codes_set(h, "orientationOfTheGridInDegrees", 255.0)
        ec.codes_set(h, "DxInMetres", 90000)
        ec.codes_set(h, "DyInMetres", 90000)
        ec.codes_set(h, "projectionCentreFlag", 0)
        ec.codes_set(h, "scanningMode", 64)
        ec.codes_set(h, "resolutionAndComponentFlags", 56)
    elif kind == "mercator":
        ec.codes_set(h, "gridDefinitionTemplateNumber", 10)
        ec.codes_set(h, "shapeOfTheEarth", 6)
        ec.codes_set(h, "Ni", nx)
        ec.codes_set(h, "Nj", ny)
        ec.codes_set(h, "LaDInDegrees", 20.0)
        ec.codes_set(h, "latitudeOfFirstGridPointInDegrees", 14.0)
        ec.codes_set(h, "longitudeOfFirstGridPointInDegrees", 228.0)
        ec.codes_set(h, "latitudeOfLastGridPointInDegrees", 58.0)
        ec.codes_set(h, "longitudeOfLastGridPointInDegrees", 302.0)
        # 74 deg over 92 steps at 20N, and the latitudes' span in Mercator y.
        r = 6371229.0
        dx = r * math.radians(74.0 / 92) * math.cos(math.radians(20.0))
        y = lambda la: r * math.cos(math.radians(20.0)) * math.log(math.tan(math.pi / 4 + math.radians(la) / 2))
        ec.codes_set(h, "DiInMetres", round(dx))
        ec.codes_set(h, "DjInMetres", round((y(58.0) - y(14.0)) / (ny - 1)))
        ec.codes_set(h, "orientationOfTheGridInDegrees", 0.0)
        ec.codes_set(h, "scanningMode", 64)
        ec.codes_set(h, "resolutionAndComponentFlags", 48)
    elif kind == "gaussian":
        # N32: all 64 Gaussian latitudes, 93 longitudes 226..299.6E; the
        # NAM values of the first 64 rows.
        ec.codes_set(h, "gridDefinitionTemplateNumber", 40)
        ec.codes_set(h, "shapeOfTheEarth", 6)
        ec.codes_set(h, "N", 32)
        ec.codes_set(h, "Ni", nx)
        ec.codes_set(h, "Nj", 64)
        ec.codes_set(h, "iScansNegatively", 0)
        ec.codes_set(h, "jScansPositively", 0)
        ec.codes_set(h, "latitudeOfFirstGridPointInDegrees", 87.863799)
        ec.codes_set(h, "latitudeOfLastGridPointInDegrees", -87.863799)
        ec.codes_set(h, "longitudeOfFirstGridPointInDegrees", 226.0)
        ec.codes_set(h, "longitudeOfLastGridPointInDegrees", 299.6)
        ec.codes_set(h, "iDirectionIncrementInDegrees", 0.8)
        ec.codes_set(h, "resolutionAndComponentFlags", 48)
        vals = vals[: nx * 64]
    elif kind == "rotated":
        ec.codes_set(h, "gridDefinitionTemplateNumber", 1)
        ec.codes_set(h, "shapeOfTheEarth", 6)
        ec.codes_set(h, "Ni", nx)
        ec.codes_set(h, "Nj", ny)
        ec.codes_set(h, "latitudeOfFirstGridPointInDegrees", -25.6)
        ec.codes_set(h, "longitudeOfFirstGridPointInDegrees", 323.2)
        ec.codes_set(h, "latitudeOfLastGridPointInDegrees", 25.6)
        ec.codes_set(h, "longitudeOfLastGridPointInDegrees", 36.8)
        ec.codes_set(h, "iDirectionIncrementInDegrees", 0.8)
        ec.codes_set(h, "jDirectionIncrementInDegrees", 0.8)
        ec.codes_set(h, "latitudeOfSouthernPoleInDegrees", -45.0)
        ec.codes_set(h, "longitudeOfSouthernPoleInDegrees", 265.0)
        ec.codes_set(h, "angleOfRotationInDegrees", 0.0)
        ec.codes_set(h, "scanningMode", 64)
        ec.codes_set(h, "resolutionAndComponentFlags", 56)
    ec.codes_set_values(h, vals)


def make_reduced(path):
    """gh, t, r, u, v at 500 and 700 hPa on ecCodes' reduced Gaussian
    sample (N32, rows of different lengths)."""
    with open(path, "wb") as out:
        for level in (500, 700):
            for cat, num in ((3, 5), (0, 0), (1, 1), (2, 2), (2, 3)):
                h = ec.codes_grib_new_from_samples("reduced_gg_pl_32_grib2")
                ec.codes_set(h, "typeOfLevel", "isobaricInhPa")
                ec.codes_set(h, "level", level)
                ec.codes_set(h, "parameterCategory", cat)
                ec.codes_set(h, "parameterNumber", num)
                ec.codes_write(h, out)
                ec.codes_release(h)


def make(src, out_dir):
    make_reduced(f"{out_dir}/reduced-gg.grib2")
    for kind in ("polar", "mercator", "rotated", "gaussian", "integer"):
        with open(f"{out_dir}/nam-{kind}.grib2", "wb") as out:
            for h in fields(src):
                if wanted(h):
                    c = ec.codes_clone(h)
                    regrid(c, kind)
                    ec.codes_write(c, out)
                    ec.codes_release(c)
                ec.codes_release(h)


def angle(h, lat, lon):
    """Radians from north to the grid's y axis (east positive), from the
    grid's parameters; 0 where u and v are earth-relative."""
    # Flag table 3.3 bit 5 (0x08): u and v along the grid's x and y.
    if ec.codes_get(h, "resolutionAndComponentFlags") & 8 == 0:
        return 0.0
    gt = ec.codes_get(h, "gridType")
    if gt == "lambert":
        lov = ec.codes_get(h, "LoVInDegrees")
        l1 = math.radians(ec.codes_get(h, "Latin1InDegrees"))
        l2 = math.radians(ec.codes_get(h, "Latin2InDegrees"))
        if abs(l1 - l2) < 1e-9:
            n = math.sin(l1)
        else:
            n = math.log(math.cos(l1) / math.cos(l2)) / math.log(
                math.tan(math.pi / 4 + l2 / 2) / math.tan(math.pi / 4 + l1 / 2)
            )
        d = (lon - lov + 180.0) % 360.0 - 180.0
        return n * math.radians(d)
    if gt == "polar_stereographic":
        lov = ec.codes_get(h, "orientationOfTheGridInDegrees")
        south = ec.codes_get(h, "projectionCentreFlag") & 128
        d = math.radians((lon - lov + 180.0) % 360.0 - 180.0)
        return -d if south else d
    if gt in ("mercator", "regular_ll", "regular_gg"):
        return 0.0
    if gt == "rotated_ll":
        # The rotated grid's y axis points at its north pole: the bearing
        # from the point to the pole (the antipode of the southern pole).
        plat = math.radians(-ec.codes_get(h, "latitudeOfSouthernPoleInDegrees"))
        plon = math.radians(ec.codes_get(h, "longitudeOfSouthernPoleInDegrees") - 180.0)
        p, l = math.radians(lat), math.radians(lon)
        y = math.sin(plon - l) * math.cos(plat)
        x = math.cos(p) * math.sin(plat) - math.sin(p) * math.cos(plat) * math.cos(plon - l)
        return math.atan2(y, x)
    raise SystemExit(f"no rotation for {gt}")


def points(path):
    out = {"places": []}
    by_level = {}
    first = None
    for h in fields(path):
        if ec.codes_get(h, "typeOfLevel") == "isobaricInhPa" and ec.codes_get(h, "shortName") in NEEDED:
            by_level.setdefault(ec.codes_get(h, "level"), {})[ec.codes_get(h, "shortName")] = h
            if first is None:
                first = h
        else:
            ec.codes_release(h)
    lats = ec.codes_get_array(first, "latitudes")
    lons = ec.codes_get_array(first, "longitudes")
    out["grid"] = ec.codes_get(first, "gridType")
    for name, lat, lon in PLACES:
        near = ec.codes_grib_find_nearest(first, lat, lon)[0]
        k = near.index
        plat, plon = float(lats[k]), float(lons[k])
        plon = (plon + 180.0) % 360.0 - 180.0
        a = angle(first, plat, plon)
        levels = []
        for lev in sorted(by_level, reverse=True):
            f = by_level[lev]
            if not NEEDED <= set(f):
                continue
            v = {s: float(ec.codes_get_values(f[s])[k]) for s in NEEDED}
            c, s = math.cos(a), math.sin(a)
            ue = c * v["u"] + s * v["v"]
            ve = -s * v["u"] + c * v["v"]
            levels.append({"hpa": lev, "gh": v["gh"], "t": v["t"], "r": v["r"], "u": ue, "v": ve,
                           "u_grid": v["u"], "v_grid": v["v"]})
        out["places"].append({"name": name, "lat": plat, "lon": plon, "index": k,
                              "angle_deg": math.degrees(a), "levels": levels})
    print(json.dumps(out))


def lcc_ij(h):
    """The fractional (i, j) of a geographic point on a Lambert conformal
    grid tangent at Latin1 = Latin2 on a sphere (NAM's), from its own
    parameters: Snyder's formulas (15-1..15-4)."""
    assert ec.codes_get(h, "gridType") == "lambert"
    assert ec.codes_get(h, "Latin1InDegrees") == ec.codes_get(h, "Latin2InDegrees")
    assert ec.codes_get(h, "scanningMode") == 64
    r = ec.codes_get(h, "radius")
    p1 = math.radians(ec.codes_get(h, "Latin1InDegrees"))
    p0 = math.radians(ec.codes_get(h, "LaDInDegrees"))
    lov = ec.codes_get(h, "LoVInDegrees")
    n = math.sin(p1)
    f = math.cos(p1) * math.tan(math.pi / 4 + p1 / 2) ** n / n
    rho0 = r * f / math.tan(math.pi / 4 + p0 / 2) ** n

    def xy(lat, lon):
        rho = r * f / math.tan(math.pi / 4 + math.radians(lat) / 2) ** n
        th = n * math.radians((lon - lov + 180.0) % 360.0 - 180.0)
        return rho * math.sin(th), rho0 - rho * math.cos(th)

    x0, y0 = xy(ec.codes_get(h, "latitudeOfFirstGridPointInDegrees"), ec.codes_get(h, "longitudeOfFirstGridPointInDegrees"))
    dx, dy = ec.codes_get(h, "DxInMetres"), ec.codes_get(h, "DyInMetres")

    def ij(lat, lon):
        x, y = xy(lat, lon)
        return (x - x0) / dx, (y - y0) / dy

    return ij


def recompute(path, grid_json, altitude):
    """Icing, DoR and risk of every planning cell from ecCodes' values:
    bilinear in the Lambert plane (winds turned east/north at the grid
    points first), levels below the ground left out, linear in height to
    the altitude, Ri from the two levels around it (DESIGN.md's readings)."""
    g = json.load(open(grid_json))
    lv = {}
    sp = orog = first = None
    for h in fields(path):
        sn, lt = ec.codes_get(h, "shortName"), ec.codes_get(h, "typeOfLevel")
        if lt == "isobaricInhPa" and sn in NEEDED:
            lv.setdefault(ec.codes_get(h, "level"), {})[sn] = ec.codes_get_values(h)
            if first is None:
                first = h
                nx = ec.codes_get(h, "Nx")
                lons = ec.codes_get_array(h, "longitudes")
                lov = ec.codes_get(h, "LoVInDegrees")
                n = math.sin(math.radians(ec.codes_get(h, "Latin1InDegrees")))
                rel = ec.codes_get(h, "resolutionAndComponentFlags") & 8
        elif lt == "surface" and sn == "sp":
            sp = ec.codes_get_values(h)
        elif lt == "surface" and sn == "orog":
            orog = ec.codes_get_values(h)
    levels = sorted((p for p in lv if NEEDED <= set(lv[p])), reverse=True)
    for p in levels:
        f = lv[p]
        if rel:
            ue, ve = [], []
            for k in range(len(f["u"])):
                a = n * math.radians((lons[k] - lov + 180.0) % 360.0 - 180.0)
                c, s = math.cos(a), math.sin(a)
                ue.append(c * f["u"][k] + s * f["v"][k])
                ve.append(-s * f["u"][k] + c * f["v"][k])
            f["u"], f["v"] = ue, ve
    ij = lcc_ij(first)

    def bil(arr, fi, fj):
        i0, j0 = min(int(math.floor(fi)), nx - 2), int(math.floor(fj))
        wi, wj = fi - i0, fj - j0
        at = lambda i, j: arr[j * nx + i]
        return ((1 - wj) * ((1 - wi) * at(i0, j0) + wi * at(i0 + 1, j0))
                + wj * ((1 - wi) * at(i0, j0 + 1) + wi * at(i0 + 1, j0 + 1)))

    out = {"ic": [], "dor": [], "risk": [], "ri": [], "t_c": [], "rh_pct": []}
    for lat in g["lat"]:
        rows = {k: [] for k in out}
        for lon in g["lon"]:
            fi, fj = ij(lat, lon)
            ps = bil(sp, fi, fj) / 100.0
            zs = bil(orog, fi, fj)
            col = []
            for p in levels:
                v = {q: bil(lv[p][q], fi, fj) for q in NEEDED}
                if p <= ps and v["gh"] >= zs:
                    col.append((p, v))
            cell = None
            if altitude >= zs:
                for (pa, a), (pb, b) in zip(col, col[1:]):
                    if a["gh"] <= altitude <= b["gh"] and b["gh"] > a["gh"]:
                        w = (altitude - a["gh"]) / (b["gh"] - a["gh"])
                        t_c = a["t"] + (b["t"] - a["t"]) * w - 273.15
                        rh = a["r"] + (b["r"] - a["r"]) * w
                        th = lambda t, p: t * (1000.0 / p) ** 0.2857
                        tha, thb = th(a["t"], pa), th(b["t"], pb)
                        dz = b["gh"] - a["gh"]
                        num = 9.80665 / (0.5 * (tha + thb)) * (thb - tha) / dz
                        sh = ((b["u"] - a["u"]) / dz) ** 2 + ((b["v"] - a["v"]) / dz) ** 2
                        ri = num / sh if sh > 0 else (math.inf if num >= 0 else -math.inf)
                        hum, tem = (rh - 50.0) * 2.0, t_c * (t_c + 14.0) / -49.0
                        ic = 0.0 if hum < 0 or tem < 0 else hum * tem
                        dor = 0 if ri > 0.5 else 1 if ri > -0.25 else 2 if ri >= -1 else 3 if ri >= -2 else 4
                        if ic == 0 and dor == 0:
                            risk = 0.0
                        elif dor == 0:
                            risk = ic / 100.0
                        elif ic == 0:
                            risk = float(dor)
                        else:
                            risk = (1 + ic / 100.0) * (1 + dor)
                        cell = (ic, dor, risk, ri if math.isfinite(ri) else None, t_c, rh)
                        break
            for k, val in zip(out, cell if cell else (None,) * 6):
                rows[k].append(val)
        for k in out:
            out[k].append(rows[k])
    print(json.dumps(out))


if __name__ == "__main__":
    if sys.argv[1] == "make":
        make(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "points":
        points(sys.argv[2])
    elif sys.argv[1] == "recompute":
        recompute(sys.argv[2], sys.argv[3], float(sys.argv[4]))
