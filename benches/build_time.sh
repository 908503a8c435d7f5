#!/usr/bin/env bash
# Build time of generated models: for each model file, a scratch library
# whose only item is `eom::model!(file = ..., OPTIONS)` is built in release
# (a library, as models/launcher/ is: its public functions are all compiled
# to machine code, where a binary's unused ones would not be), then
# the model file is touched (what an edit does) and the crate rebuilt; the
# rebuild's wall time and the peak memory of the build (GNU time's maximum
# resident set, the largest process: rustc) are printed. rustc runs with
# its default stack (RUST_MIN_STACK unset), so a model whose generated code
# needs a larger one fails here.
#
#   bash benches/build_time.sh [MODEL.eom[:linearize] ...]
#
# Default: the launcher in its three sizes, with and without the Jacobians.
# The scratch crates live in target/build-time and build into the
# repository's own target directory with its release profile, so eom and
# its dependencies are the release build's (built once if missing; the
# workspace's Cargo.lock pins the same versions).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$root/target/build-time"
mkdir -p "$work"
unset RUST_MIN_STACK
models=("$@")
if [ ${#models[@]} -eq 0 ]; then
    models=(models/launcher.eom models/launcher.eom:linearize
            tests/models/launcher_3x4.eom tests/models/launcher_4x6.eom tests/models/launcher_4x6.eom:linearize)
fi
for spec in "${models[@]}"; do
    if [ ! -f "$root/${spec%%:*}" ]; then
        echo "build_time.sh: no model file $root/${spec%%:*}" >&2
        exit 2
    fi
done
printf '%-40s %10s %12s\n' "model" "rebuild s" "peak MB"
for spec in "${models[@]}"; do
    file="${spec%%:*}"
    opt=""
    [ "$spec" != "$file" ] && opt=", ${spec#*:}"
    name="m_$(echo "$spec" | tr -c 'a-zA-Z0-9\n' '_')"
    crate="$work/$name"
    mkdir -p "$crate/src"
    cp "$root/$file" "$crate/model.eom"
    # the workspace's versions of every dependency, so that the release
    # build's artifacts are reused
    [ -f "$crate/Cargo.lock" ] || cp "$root/Cargo.lock" "$crate/Cargo.lock"
    cat > "$crate/Cargo.toml" <<TOML
[package]
name = "$name"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
eom = { path = "$root" }

[workspace]

[profile.release.build-override]
opt-level = 3
TOML
    rm -f "$crate/src/main.rs"
    cat > "$crate/src/lib.rs" <<RS
eom::model!(file = "model.eom"$opt);

/// The model's sizes (a use of the generated type).
pub const NQ_NV: (usize, usize) = (NQ, NV);
RS
    # the model's type name, for NQ/NV
    model_name=$(grep -m1 -oE '^model [A-Za-z0-9_]+' "$crate/model.eom" | cut -d' ' -f2)
    sed -i "s/(NQ, NV)/($model_name::NQ, $model_name::NV)/" "$crate/src/lib.rs"
    (cd "$crate" && CARGO_TARGET_DIR="$root/target" cargo build --release --quiet)
    touch "$crate/model.eom"
    start=$(date +%s.%N)
    peak=$( { cd "$crate" && CARGO_TARGET_DIR="$root/target" /usr/bin/time -f '%M' cargo build --release --quiet; } 2>&1 | tail -1)
    end=$(date +%s.%N)
    printf '%-40s %10.1f %12.0f\n' "$spec" "$(echo "$end - $start" | bc)" "$(echo "$peak / 1024" | bc)"
done
