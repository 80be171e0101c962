#!/bin/sh
# Flights on the evolving weather against flights on the frozen products
# (docs/evolve-study.md, "Flying on the evolving weather"): both paper
# missions, 10 take-off days, `wxplan fly --json` with planning.weather
# frozen and evolving. Prints one line per flight: mission, day, weather,
# reached, flight time (h), distance (km), risk degree, blocked steps,
# replans, replans made on the evolving weather.
# Run from the repository after `cargo build --release`.
set -eu
bin=${WXPLAN:-target/release/wxplan}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for m in kmg-dlc jgn-foc; do
  for day in 2020-05-26 2020-05-27 2020-05-28 2020-05-29 2020-05-30 \
             2020-05-31 2020-06-01 2020-06-02 2020-06-03 2020-06-04; do
    for w in frozen evolving; do
      f="$tmp/$m-$day-$w.toml"
      sed "s/^takeoff = .*/takeoff = ${day}T00:00:00Z/" "missions/$m.toml" > "$f"
      printf '\n[planning]\nweather = "%s"\n' "$w" >> "$f"
      "$bin" fly "$f" --json > "$tmp/out.json" || true
      python3 - "$m" "$day" "$w" "$tmp/out.json" <<'PY'
import json, sys
m, day, w, path = sys.argv[1:]
d = json.load(open(path))
ev = sum(1 for r in d["replans"] if r["evolving"])
x = d["metrics"]
print(m, day, w, d["reached"], round(x["flight_time_h"], 3), round(x["distance_km"], 1),
      round(x["risk_degree"], 3), d.get("blocked_steps"), len(d["replans"]), ev)
PY
    done
  done
done
