#!/usr/bin/env bash
# Peer benchmark for fatigue-signals: NeuroKit2 / wfdb vs ours (speed and R-peak accuracy).
# Makes its own venv at .venv-bench (peers are benchmark tools, not product dependencies),
# builds our examples in release, and runs benches/signals_peer.py.
#   benches/signals.sh            (CARGO_TARGET_DIR is honoured)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
data="$root/../shared/data"
if [ ! -d "$data" ]; then
    echo "SKIP: $data not found; the peer benchmark needs ../shared/data" >&2
    exit 0
fi
venv="$root/.venv-bench"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -c "import neurokit2, wfdb, numpy, scipy, pandas" 2>/dev/null ||
    "$venv/bin/pip" install --quiet neurokit2 wfdb numpy scipy pandas
target="${CARGO_TARGET_DIR:-$root/target}"
(cd "$root" && CARGO_TARGET_DIR="$target" cargo build --release --quiet -p fatigue-signals --example bench --example mitdb_score --example e4_hr)
exec "$venv/bin/python" "$root/benches/signals_peer.py" --target-dir "$target"
