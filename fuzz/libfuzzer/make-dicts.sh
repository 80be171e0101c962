#!/bin/sh
# Writes the libFuzzer dictionaries (dict/*.dict) from the sources: the field
# names of the serde structs of each format, the table names and keys of the
# shipped TOML files, TOML syntax and values at the edges. Run from the
# repository root: fuzz/libfuzzer/make-dicts.sh
set -eu
out=fuzz/libfuzzer/dict
mkdir -p "$out"

fields() { # the `name: Type` fields of the given sources
    sed -n 's/^ *\(pub \)\{0,1\}\([a-z][a-z0-9_]*\): .*/\2/p' "$@"
}
tomlkeys() { # keys and [tables] of the given TOML files
    sed -n -e 's/^ *\([a-z][a-z0-9_-]*\) *=.*/\1/p' \
        -e 's/^ *\[\{1,2\}\([a-z0-9_.-]*\)\]\{1,2\}.*/\1/p' "$@"
}
syntax() {
    printf '%s\n' '=' '[' ']' '[[' ']]' '{' '}' ',' '"' "'" '"""' "'''" '#' '.' \
        'true' 'false' 'nan' 'inf' '-inf' '+inf' '1e308' '-1e308' '1e-20' '0' '-0.0' \
        '18446744073709551615' '-9223372036854775808' '4294967296' '1_000' '0x7f' \
        '2020-05-26T00:00:00Z' '2020-05-26' '00:00:00' '1979-05-27T07:32:00-08:00'
}
dict() { # quote each word for libFuzzer
    sort -u | sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/.*/"&"/'
}

{ fields src/mission/mod.rs src/mission/planners.rs src/export/mod.rs src/evolve/config.rs
  tomlkeys missions/*.toml docs/*.toml docs/results/*.toml
  printf '%s\n' synthetic grib optimal iiwd aco ga qlearn paper
  syntax; } | dict > "$out/mission.dict"
{ fields src/flight/events.rs
  tomlkeys missions/*-hazards.toml missions/*-forecasts.toml
  syntax; } | dict > "$out/events.dict"
{ fields src/app/config.rs src/app/keys.rs
  sed -n 's/^ *[A-Z][A-Za-z]* = "\([a-z_]*\)", *\[.*/\1/p' src/app/bindings.rs
  printf '%s\n' keys max-fps level-step-m export-dir start-rate cycle-layer \
      ctrl+ shift+ alt+ space enter esc tab backspace left right up down f1 f12
  syntax; } | dict > "$out/console_config.dict"
{ sed -n 's/^ *"\([a-z][a-z0-9-]*\)" *=>.*/\1/p' src/tui/script.rs src/app/keys.rs
  printf '%s\n' wait-iter wait-done screen wait-flight wait-flight-h wait-steps \
      wait-replans wait-avoid ctrl+ shift+ alt+ space enter esc tab left right \
      f5 '#' ' ' '18446744073709551615' '1e308' 'nan' '-1' '0'; } | dict > "$out/key_script.dict"
wc -l "$out"/*.dict
