#!/usr/bin/env bash
# Issue 28's ablation: the losses that ask for motion, each alone against the same baseline and
# budget (H 256, one seed, a fixed number of steps), validated on S6 and scored on S6: the
# validation subject chooses, the test subject S5 is not read here.
# Writes OUT/<variant>/ (train.txt, train_log.csv, best.safetensors, evaluate.txt) and OUT/table.md.
#
# Usage: scripts/motion_ablation.sh [H36M_DIR] [OUT]   environment: STEPS (3000), HIDDEN (256),
#        SEED (1), JOBS (2: variants trained at once, one thread each), VARIANTS (space-separated)
# "res" is issue 11's recipe (all actions, mirrored, residual decoder, no position term); "base" is res without the
# residual decoder; -pos<W> adds the joint-position term at weight W; -lc the latent consistency
# term at the anchor's weight 0.001, -lc01 at 0.1; -dual the second decoder of the other form (the
# commands decode with the first: res-pos5-dual and base-pos5-dual train the same pair of decoders
# and are scored through either); -adv the critic at weight 0.001, -adv01 at 0.01; -advs01 and
# -advs1 the critic judging the prior draws' decodings too, at 0.01 and 0.1; "anchor" is Jang &
# Lee's combination: both decoders, positions at 5, consistency and critic at 0.001. (These name every
# option they change from round 4's defaults; since then train's defaults carry the critic at 0.1 on
# samples too, so rerun them with --adversarial-weight 0 to reproduce round 4.) "default" is train's
# recipe as it stands, -sm<W> adds the speed-matching term at weight W, -am<W> the acceleration-matching
# term, -mom<W> the prior samples' moment term (round 8 ran it with three kinds of feature, round 9 with four),
# -smmd<W> their features' MMD (round 10), -scov<W> their features' second-moment term (round 11);
# -fix: those terms in the training set's units, not each batch's (round 12); -lin: a linear map of the
# whole clip beside the GRUs on both sides, -lindec: on the decoder's side alone (round 13).
set -euo pipefail
cd "$(dirname "$0")/.."

data=${1:-../shared/data/h36m}
out=${2:-out/motion_ablation}
steps=${STEPS:-3000}
hidden=${HIDDEN:-256}
seed=${SEED:-1}
jobs=${JOBS:-2}
bin=${MWAE_BINARY:-build/release/apps/motion-wae}
[[ -x $bin ]] || { echo "build first: scripts/setup.sh build/release (or set MWAE_BINARY)" >&2; exit 2; }

declare -A extra=(
  [res]="--residual --position-weight 0"
  [base]="--no-residual --position-weight 0"
  [res-pos1]="--residual --position-weight 1"
  [res-pos5]="--residual --position-weight 5"
  [base-pos5]="--no-residual --position-weight 5"
  [res-lc]="--residual --position-weight 0 --latent-consistency 0.001"
  [res-lc01]="--residual --position-weight 0 --latent-consistency 0.1"
  [res-pos5-dual]="--residual --position-weight 5 --dual-decoder"
  [base-pos5-dual]="--no-residual --position-weight 5 --dual-decoder"
  [res-pos5-adv]="--residual --position-weight 5 --adversarial-weight 0.001"
  [res-pos5-adv01]="--residual --position-weight 5 --adversarial-weight 0.01"
  [res-pos5-advs01]="--residual --position-weight 5 --adversarial-weight 0.01 --adversarial-samples"
  [res-pos5-advs1]="--residual --position-weight 5 --adversarial-weight 0.1 --adversarial-samples"
  [default]=""
  [default-sm1]="--speed-match 1"
  [default-sm5]="--speed-match 5"
  [default-sm10]="--speed-match 10"
  [default-sm20]="--speed-match 20"
  [default-am1]="--accel-match 1"
  [default-am5]="--accel-match 5"
  [default-am20]="--accel-match 20"
  [default-mom1]="--sample-moments 1"
  [default-mom2]="--sample-moments 2"
  [default-mom3]="--sample-moments 3"
  [default-mom5]="--sample-moments 5"
  [default-mom1-smmd0.3]="--sample-moments 1 --sample-mmd 0.3"
  [default-mom1-smmd1]="--sample-moments 1 --sample-mmd 1"
  [default-mom1-smmd3]="--sample-moments 1 --sample-mmd 3"
  [default-mom1-scov1]="--sample-moments 1 --sample-covariance 1"
  [default-mom1-scov3]="--sample-moments 1 --sample-covariance 3"
  [default-mom1-smmd1-scov1]="--sample-moments 1 --sample-mmd 1 --sample-covariance 1"
  [default-mom1-smmd1-scov3]="--sample-moments 1 --sample-mmd 1 --sample-covariance 3"
  [default-mom1-scov1-fix]="--sample-moments 1 --sample-covariance 1 --sample-units training"
  [default-mom1-smmd1-scov1-fix]="--sample-moments 1 --sample-mmd 1 --sample-covariance 1 --sample-units training"
  [default-mom1-fix]="--sample-moments 1 --sample-units training"
  [default-mom1-lin]="--sample-moments 1 --linear-encoder --linear-decoder"
  [default-mom1-lindec]="--sample-moments 1 --linear-decoder"
  [default-mom1-smmd1-lindec]="--sample-moments 1 --sample-mmd 1 --linear-decoder"
  [anchor]="--residual --position-weight 5 --dual-decoder --latent-consistency 0.001 --adversarial-weight 0.001"
)
variants=${VARIANTS:-res base res-pos5 base-pos5}
for v in $variants; do
  [[ -n ${extra[$v]+x} ]] || { echo "unknown variant $v (known: ${!extra[*]})" >&2; exit 2; }
done

run_one() {
  local v=$1 dir=$out/$1
  mkdir -p "$dir"
  if [[ ! -f $dir/final.safetensors ]]; then
    # shellcheck disable=SC2086
    "$bin" train --data "$data" --actions all --mirror ${extra[$v]} --hidden "$hidden" --steps "$steps" \
      --log-every 250 --checkpoint-every 1000 --threads 1 --seed "$seed" --out "$dir" > "$dir/train.txt" 2>&1 ||
      { echo "training $v failed: $dir/train.txt" >&2; tail -5 "$dir/train.txt" >&2; return 1; }
  fi
  "$bin" evaluate --data "$data" --test-subjects S6 --actions all --checkpoint "$dir/best.safetensors" --json \
    --out "$dir/evaluate" > "$dir/evaluate.txt" 2>&1 || { cat "$dir/evaluate.txt" >&2; return 1; }
}
pids=()
failed=0
for v in $variants; do
  run_one "$v" &
  pids+=($!)
  if ((${#pids[@]} >= jobs)); then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
((failed == 0)) || exit 1

python3 - "$out" $variants <<'PY'
import json, sys, pathlib, csv
out = pathlib.Path(sys.argv[1])
head = ("| variant | S6 val rec (best) | at step | model / mean pose | model / still pose | model / PCA-Z | model / PCA-2Z "
        "| MPJPE mm | MPJPE / still | rec. speed | rec. accel. | samples: C2ST vs training | speed | accel. | spectrum KL "
        "| memorization | seconds |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n")
lines = []
ref = None
for v in sys.argv[2:]:
    d = out / v
    log = list(csv.DictReader(open(d / "train_log.csv")))
    best = min(log, key=lambda r: float(r["val_reconstruction"]))
    ev = json.loads((d / "evaluate.txt").read_text().strip().splitlines()[-1])
    num = lambda x, f=".3f": "-" if x is None else format(x, f)
    ratio = lambda a, b: None if a is None or not b else a / b
    rec, smp = ev["reconstruction_to_real_by_feature"], ev["sample_to_real_by_feature"]
    g = ev["generated"]["sample"]
    ref = ev
    lines.append(f'| {v} | {float(best["val_reconstruction"]):.4f} | {best["step"]} | {num(ev["ratio_to_mean_pose"])} '
                 f'| {num(ev["ratio_to_still_pose"])} | {num(ev["ratio_to_pca"])} | {num(ev["ratio_to_pca_double"])} '
                 f'| {num(ev["position_error_mm"], ".1f")} | {num(ratio(ev["position_error_mm"], ev["position_error_mm_still_pose"]))} '
                 f'| {num(rec["speed (mean |velocity|)"], ".2f")} | {num(rec["acceleration (mean |acceleration|)"], ".2f")} '
                 f'| {num(g["c2st_training"])} | {num(smp["speed (mean |velocity|)"], ".2f")} '
                 f'| {num(smp["acceleration (mean |acceleration|)"], ".2f")} | {num(g["spectrum_kl_training"])} '
                 f'| {num(g["memorization"])} | {float(log[-1]["seconds"]):.0f} |\n')
p = ref["generated"]["pca"]
num = lambda x, f=".3f": "-" if x is None else format(x, f)
tail = (f'\nReferences on S6 (the last variant\'s units): C2ST of two takes of the training people '
        f'{num(ref["c2st_reference"])}, their spectrum KL {num(ref["spectrum_kl_reference"])}; PCA-Z\'s Gaussian samples: '
        f'C2ST vs training {num(p["c2st_training"])}, speed {num(ref["pca_to_real_by_feature"]["speed (mean |velocity|)"], ".2f")}, '
        f'spectrum KL {num(p["spectrum_kl_training"])}, memorization {num(p["memorization"])}.\n')
(out / "table.md").write_text(head + "".join(lines) + tail)
print((out / "table.md").read_text())
PY
