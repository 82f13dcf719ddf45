#!/usr/bin/env bash
# Interoperability: umv serve (Fast DDS, its default transport: UDPv4 on 127.0.0.1) and a
# client built on Cyclone DDS, whose only settings are the loopback interface and the
# service's address as a unicast peer. The client must read states, ride at 1 m/s, trigger a
# MiniHop and get its successful result. Run from the repository root: cyclone_interop.sh UMV CLIENT
set -euo pipefail
umv="$1" client="$2"
domain=$((228 + $$ % 4))
log=$(mktemp)
"$umv" serve --policy policies/minihop/policy.bin --domain "$domain" --time-scale 2 --quiet >"$log" 2>&1 &
serve=$!
trap 'kill -INT $serve 2>/dev/null || true; wait $serve 2>/dev/null || true; rm -f "$log"' EXIT
export CYCLONEDDS_URI='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><Peers><Peer address="127.0.0.1"/></Peers><ParticipantIndex>auto</ParticipantIndex></Discovery></Domain></CycloneDDS>'
out=$(timeout 40 "$client" "$domain") || { echo "cyclone client failed: $out"; cat "$log"; exit 1; }
echo "$out"
python3 - "$out" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
assert r["states"] >= 50, f"only {r['states']} states reached the Cyclone DDS client"
assert r["stunt"] == "MiniHop" and r["success"] is True, f"no successful MiniHop result: {r}"
PY
