# tools/run_day.sh --chargers ocpp (docs/ocpp.md "A day over OCPP"): one pev-charger per
# station, station i on 127.0.0.(2 + i):$charger_port (one TCP port for the whole fleet; security
# profile 1, on loopback), all writing their state
# into the day's state directory, and one process of simulated charge points
# (tools/ocpp/day_charge_points.py) in lockstep with the horizons: before horizon k, ocpp_day_step
# has every charge point meter slot k-1, unplug the EVs leaving at k and plug in (and declare) the
# ones arriving at k, and waits until it has. Sourced by run_day.sh; needs $here, $bin, $out,
# $state, $config, $k0, $k1, $charger_port, $ignore_chargers, $charger_mix (mixed, or watts: no
# amps-only charger).

ocpp_pids=()
ocpp_sim_pid=""

# Each endpoint's rate unit, cycled over the stations: the charge point mix of
# day_charge_points.py (with --charger-mix mixed, stations 1 mod 4 take amps only). The fleet is
# told the same as station.charger_unit (run_day.sh adds this --set to every fleet process and
# pev-day, and ocpp_day_start writes it to OUT/ocpp/fleet_set for a pev-sim of the same day), so
# the fleet's actuator rounds each limit as that station's charger does (docs/ocpp.md "Profiles").
ocpp_day_units() { if [ "$charger_mix" = mixed ]; then echo "W A W W"; else echo "W"; fi; }
ocpp_day_fleet_set() { local u; u=$(ocpp_day_units); echo "station.charger_unit=[${u// /,}]"; }

ocpp_day_stop() {
  local p
  [ -z "$ocpp_sim_pid" ] || kill "$ocpp_sim_pid" 2>/dev/null
  for p in "${ocpp_pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${ocpp_pids[@]}" $ocpp_sim_pid; do wait "$p" 2>/dev/null; done
  ocpp_pids=(); ocpp_sim_pid=""
}

# The endpoints' configs (one per station, the charge point mix of day_charge_points.py: the
# units of ocpp_day_units, stations 2 mod 5 at most 24 periods), then the endpoints and the
# charge points.
ocpp_day_start() {
  local dir="$out/ocpp" n i extra units
  mkdir -p "$dir/control" "$dir/logs"
  read -r -a units <<< "$(ocpp_day_units)"
  ocpp_day_fleet_set > "$dir/fleet_set"
  rm -f "$dir/control/go" "$dir/control/done"
  printf 'pevsched-day-password-0001\n' > "$dir/pw"
  n=$("$here/.venv/bin/python" -c 'import sys,yaml; print(int(yaml.safe_load(open(sys.argv[1]))["fleet"].get("stations", 40)))' "$config") || return 2
  for ((i = 0; i < n; i++)); do
    extra="  rate_unit: ${units[i % ${#units[@]}]}"$'\n'
    [ $((i % 5)) -eq 2 ] && extra+="  max_periods: 24"$'\n' || extra+="  max_periods: 96"$'\n'
    printf 'ocpp:\n  listen_address: 127.0.0.%d\n  port: %d\n  charge_point_id: CP%d\n  station: %d\n  password_file: pw\n  safe_share_kw: 3.7\n  security_profile: 1\n  call_timeout_s: 30\n  meter_interval_s: 900\n%s' \
      "$((2 + i))" "$charger_port" "$i" "$i" "$extra" > "$dir/charger_$i.yaml"
    "$bin/pev-charger" --config "$dir/charger_$i.yaml" --state-dir "$state" 2> "$dir/logs/charger_$i.log" &
    ocpp_pids+=($!)
  done
  "$here/.venv/bin/python" "$here/tools/ocpp/day_charge_points.py" --config "$config" --from "$k0" --to "$k1" \
    --port "$charger_port" --password-file "$dir/pw" --state "$state" --control "$dir/control" \
    --declare "$bin/pev-declare" --log "$dir/charge_points.json" --ignore "$ignore_chargers" --mix "$charger_mix" 2> "$dir/logs/charge_points.log" &
  ocpp_sim_pid=$!
}

# Slot k begins for the charge points; returns once they have acted on it (a readiness wait:
# 600 s at most, then the day stops with exit 1).
ocpp_day_step() {
  local k=$1 dir="$out/ocpp/control" i done_k
  printf '%s\n' "$k" > "$dir/go.tmp" && mv "$dir/go.tmp" "$dir/go"
  for ((i = 0; i < 12000; i++)); do
    done_k=$(cat "$dir/done" 2>/dev/null)
    [ "$done_k" = "$k" ] && return 0
    kill -0 "$ocpp_sim_pid" 2>/dev/null || { echo "run_day: the charge points exited before slot $k (see $out/ocpp/logs)" >&2; return 1; }
    sleep 0.05
  done
  echo "run_day: the charge points did not finish slot $k" >&2
  return 1
}

# The last slot's metering, then the charge points' log, then the endpoints stop.
ocpp_day_finish() {
  ocpp_day_step $((k1 + 1)) || return 1
  wait "$ocpp_sim_pid"; local code=$?
  ocpp_sim_pid=""
  ocpp_day_stop
  return $code
}
