#!/usr/bin/env bash
# usage: fuzz/check-grib-outputs.sh BIN OUTDIR [DATA]
# The behaviour-unchanged check of the GRIB2 reader: `inspect` (text, --json,
# --at twice) of every file in DATA (default ../shared/data beside the
# checkout, else /work/shared/data) and `grid` (text, --json) of the GFS
# mission pointed at each file, plus a mission across the date line.
# Compare two binaries with `diff -r OUT_A OUT_B`.
set -u
BIN=$1; OUT=$2; mkdir -p "$OUT/missions"
ROOT=$(cd "$(dirname "$0")/.." && pwd)
D=${3:-$ROOT/../shared/data}; [ -d "$D" ] || D=/work/shared/data
M=$ROOT/missions/gfs-2011-01-15-china.toml
for f in "$D"/*.grib*; do b=$(basename "$f")
  sed -e "s#^files = .*#files = [\"$f\"]#" -e "s#^name = .*#name = \"$b\"#" "$M" > "$OUT/missions/$b.toml"
  "$BIN" inspect "$f" > "$OUT/$b.inspect.txt" 2>&1; echo "rc=$?" >> "$OUT/$b.inspect.txt"
  "$BIN" inspect --json "$f" > "$OUT/$b.inspect.json" 2>&1; echo "rc=$?" >> "$OUT/$b.inspect.json"
  "$BIN" inspect --at 30,110 --json "$f" > "$OUT/$b.at.json" 2>&1; echo "rc=$?" >> "$OUT/$b.at.json"
  "$BIN" inspect --at 35.3,-178.9 "$f" > "$OUT/$b.at2.txt" 2>&1; echo "rc=$?" >> "$OUT/$b.at2.txt"
done
sed -e 's#^start = .*#start = { name = "A", lat = 40.0, lon = 175.0 }#' -e 's#^dest = .*#dest = { name = "B", lat = 45.0, lon = -172.0 }#' \
    -e "s#^files = .*#files = [\"$D/gfs.t12z.pgrbf120.2p5deg.grib2\"]#" -e 's#^altitude_m = .*#altitude_m = 3000.0#' "$M" > "$OUT/missions/gfs-pacific.toml"
for m in "$OUT"/missions/*.toml; do b=$(basename "$m" .toml)
  "$BIN" grid --json "$m" 2>&1 | sed "s#$OUT/missions/##g" > "$OUT/$b.grid.json"; echo "rc=$?" >> "$OUT/$b.grid.json"
  "$BIN" grid "$m" 2>&1 | sed "s#$OUT/missions/##g" > "$OUT/$b.grid.txt"; echo "rc=$?" >> "$OUT/$b.grid.txt"
done
