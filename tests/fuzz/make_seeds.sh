#!/usr/bin/env bash
# Writes the seed corpora of the fuzz targets (corpus/<target>/seed_*) from a tiny model trained on
# the synthetic data, so that each seed is a file the program itself writes (real Human3.6M files
# are not committed; bench/fuzz.sh adds their first lines from $H36M_DIR when it fuzzes).
#   tests/fuzz/make_seeds.sh build/dev/apps/motion-wae
set -euo pipefail
binary=$(realpath "${1:?usage: make_seeds.sh MOTION_WAE_BINARY}")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$binary" train --steps 6 --log-every 1 --hidden 2 --latent 2 --frames 4 --batch 2 --actions walking \
  --synthetic-dir "$work/synthetic" --out "$work/run" > /dev/null
"$binary" sample --checkpoint "$work/run/final.safetensors" --count 2 --out "$work/sample" --view > /dev/null

seed() {  # seed TARGET NAME: stdin becomes corpus/TARGET/seed_NAME
  mkdir -p "$here/corpus/$1"
  cat > "$here/corpus/$1/seed_$2"
}
head -n 3 "$work/synthetic/S5/walking_1.txt" | seed h36m_text three_frames.txt
head -n 1 "$work/synthetic/S5/walking_1.txt" | tr -d '\n' | seed h36m_text one_frame_no_newline.txt
head -n 2 "$work/synthetic/S5/walking_1.txt" | sed 's/$/\r/' | seed h36m_text crlf.txt
head -n 3 "$work/synthetic/S5/walking_1.txt" | gzip -n | seed h36m_gzip three_frames.txt.gz
seed bvh sample.bvh < "$work/sample/sample_00.bvh"
seed safetensors checkpoint.safetensors < "$work/run/final.safetensors"
seed checkpoint final.safetensors < "$work/run/final.safetensors"
seed train_log train_log.csv < "$work/run/train_log.csv"
head -c -20 "$work/run/train_log.csv" | seed train_log cut_short.csv
seed view_layout view.json < "$work/sample/view.json"
printf '{"title": "predict", "rows": [{"label": "S5", "clips": [{"file": "a.bvh", "boundary": 2}, {"file": "b.bvh", "label": "truth"}]}]}' |
  seed view_layout boundary.json
# safetensors beside ours: F64, a scalar (shape []), an empty tensor, no metadata, header padding
python3 - "$here/corpus/safetensors" <<'PY'
import json, struct, sys
def write(name, header, data):
    text = json.dumps(header).encode()
    text += b" " * (-len(text) % 8)
    with open(f"{sys.argv[1]}/seed_{name}", "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + data)
write("f64_scalar_empty.safetensors",
      {"a": {"dtype": "F64", "shape": [], "data_offsets": [0, 8]},
       "b": {"dtype": "F32", "shape": [0, 3], "data_offsets": [8, 8]},
       "c": {"dtype": "F32", "shape": [2], "data_offsets": [8, 16]}},
      struct.pack("<d2f", 1.5, -2.0, 3.0e38))
write("metadata_only.safetensors", {"__metadata__": {"step": "3", "format": "pt"}}, b"")
PY
ls -l "$here"/corpus/*
