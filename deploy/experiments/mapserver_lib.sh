# Shared by the experiment scripts (source it): starts a mapserver on a free loopback port with a
# vehicle and an operator token, merging only when the script runs `mapctl merge`.
#
# start_mapserver NAME DB WORK: needs $bin, $py and a fail function; sets vehicle_token,
# operator_token, port, url, server_pid and auth (the operator's curl header), writes
# WORK/tokens.txt and WORK/mapserver.log, and stops the server when the script exits.
start_mapserver() {
  local name="$1" db="$2" work="$3"
  vehicle_token="$name-vehicle-$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')"
  operator_token="$name-operator-$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')"
  printf '%s vehicle %s-vehicles\n%s operator %s-experiment\n' \
    "$vehicle_token" "$name" "$operator_token" "$name" > "$work/tokens.txt"
  port="$("$py" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
  url="http://127.0.0.1:$port"
  "$bin/mapserver" --db "$db" --listen "127.0.0.1:$port" --tokens "$work/tokens.txt" \
    --merge-interval-s 0 --log-level warning > "$work/mapserver.log" 2>&1 &
  server_pid=$!
  trap 'kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT
  for _ in $(seq 100); do
    curl -sf "$url/healthz" >/dev/null 2>&1 && break
    kill -0 "$server_pid" 2>/dev/null || fail "mapserver exited: $(tail -3 "$work/mapserver.log")"
    sleep 0.1
  done
  curl -sf "$url/healthz" >/dev/null || fail "mapserver did not answer on $url"
  auth=(-H "Authorization: Bearer $operator_token")
}
